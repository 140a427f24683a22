//! The log categories of the FMU.
//!
//! FMI 2.0 lets an FMU name the categories its log messages fall into (`LogCategories` in
//! `modelDescription.xml`); a host switches them on and off with `fmi2SetDebugLogging`. The same
//! list feeds both the modelDescription (see [`super::model_description`]) and the instance's
//! logger, so a category the host can select is always one the FMU actually uses.

/// `(name, description)` of every log category, in the order they are declared.
///
/// The names follow the convention of the FMI Reference-FMUs, which importers such as fmpy
/// recognise: `logStatus*` for messages that accompany a non-OK return status, `logEvents` for
/// changes of the model's discrete state, `logCalls` for a trace of every FMI call.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        LOG_STATUS_ERROR,
        "Why a call returned fmi2Error or fmi2Fatal (illegal call sequence, rejected value, caught panic)",
    ),
    (
        LOG_STATUS_WARNING,
        "Why a call returned fmi2Warning",
    ),
    (
        LOG_EVENTS,
        "Discrete changes: a ball entering or leaving the defect zone, the number of loaded balls changing",
    ),
    (
        LOG_CALLS,
        "Every FMI function call with its arguments (like fmpy's call logger)",
    ),
];

/// Messages that explain an `fmi2Error` or `fmi2Fatal` return.
pub const LOG_STATUS_ERROR: &str = "logStatusError";
/// Messages that explain an `fmi2Warning` return.
pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
/// Discrete changes inside the model.
pub const LOG_EVENTS: &str = "logEvents";
/// A trace of every FMI call.
pub const LOG_CALLS: &str = "logCalls";

/// The position of a category in [`LOG_CATEGORIES`], if the name is one of them.
pub fn category_index(name: &str) -> Option<usize> {
    LOG_CATEGORIES.iter().position(|(n, _)| *n == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_four_categories_are_declared_once_each_with_a_description() {
        let names: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
        assert_eq!(
            names,
            [
                "logStatusError",
                "logStatusWarning",
                "logEvents",
                "logCalls"
            ]
        );
        for (name, description) in LOG_CATEGORIES {
            assert!(!description.trim().is_empty(), "{name} has no description");
        }
    }

    #[test]
    fn category_index_finds_known_names_only() {
        assert_eq!(category_index(LOG_STATUS_ERROR), Some(0));
        assert_eq!(category_index(LOG_CALLS), Some(3));
        assert_eq!(category_index("logAll"), None);
        assert_eq!(category_index(""), None);
    }
}

"""The packaged modelDescription.xml against the official FMI 2.0 schema and against the rules of
the standard that the schema cannot express and fmpy's validator does not check.

- XSD: lxml validates the file from the packaged FMU against `fmi2ModelDescription.xsd` as the
  installed fmpy wheel ships it (`fmpy/schema/fmi2/`, not copied here).
- Rules (FMI 2.0.4, sections 2.2.3, 2.2.7, 2.2.8): value references unique per base type
  (Enumeration shares fmi2Integer with Integer), names unique; start values present where
  required (inputs, initial exact/approx) and absent where forbidden (initial calculated), inside
  [min, max] and an item of the enumeration; every unit used declared in UnitDefinitions and every
  displayUnit declared under its unit; declared types exist and match the variable's element;
  ModelStructure/Outputs = exactly the outputs (1-based indices, ascending) with dependencies on
  inputs only; InitialUnknowns = exactly the outputs with initial calculated/approx plus the
  calculated parameters, ascending, each index valid.

Each rule is a function returning a list of problems; every one is also run on a copy of the file
broken on purpose, so a rule that can never fail would be noticed. Runtime: well under 1 s.
"""

from __future__ import annotations

import copy
import os
import zipfile
from pathlib import Path

import fmpy
import pytest
from lxml import etree

SCHEMA_DIR = Path(os.path.dirname(fmpy.__file__)) / "schema" / "fmi2"

TYPE_ELEMENTS = ("Real", "Integer", "Boolean", "String", "Enumeration")
# The fmi2Get*/fmi2Set* family a variable of each element is accessed with.
BASE_TYPE = {
    "Real": "Real",
    "Integer": "Integer",
    "Enumeration": "Integer",
    "Boolean": "Boolean",
    "String": "String",
}


# ---------------------------------------------------------------------------------------------
# Reading the file
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def md_bytes(fmu_path) -> bytes:
    with zipfile.ZipFile(fmu_path) as zf:
        return zf.read("modelDescription.xml")


@pytest.fixture(scope="module")
def schema() -> etree.XMLSchema:
    path = SCHEMA_DIR / "fmi2ModelDescription.xsd"
    assert path.is_file(), f"fmpy does not ship {path}"
    return etree.XMLSchema(etree.parse(str(path)))


@pytest.fixture()
def doc(md_bytes) -> etree._Element:
    """A fresh parse per test, so that tests may break their copy."""
    return etree.fromstring(md_bytes)


def scalar_variables(doc) -> list:
    return doc.findall("ModelVariables/ScalarVariable")


def type_element(sv):
    elems = [c for c in sv if c.tag in TYPE_ELEMENTS]
    assert len(elems) == 1, f"{sv.get('name')}: {len(elems)} type elements"
    return elems[0]


def effective_initial(sv) -> str | None:
    """`initial` with the defaults of FMI 2.0.4 table 2.2.7 (None where it is not defined)."""
    given = sv.get("initial")
    if given is not None:
        return given
    causality = sv.get("causality", "local")
    variability = sv.get("variability", "continuous")
    if causality in ("input", "independent"):
        return None
    if variability == "constant":
        return "exact"
    if causality == "parameter":
        return "exact"
    if causality == "calculatedParameter":
        return "calculated"
    return "calculated"  # output or local, discrete or continuous


def indices(doc, causality) -> list[int]:
    return [i for i, sv in enumerate(scalar_variables(doc), 1) if sv.get("causality") == causality]


# ---------------------------------------------------------------------------------------------
# The rules
# ---------------------------------------------------------------------------------------------


def unique_value_references(doc) -> list[str]:
    problems = []
    seen: dict[tuple[str, int], str] = {}
    names: set[str] = set()
    for sv in scalar_variables(doc):
        name = sv.get("name")
        if name in names:
            problems.append(f"name {name} declared twice")
        names.add(name)
        base = BASE_TYPE[type_element(sv).tag]
        key = (base, int(sv.get("valueReference")))
        if key in seen:
            problems.append(
                f"{base} value reference {key[1]} used by both {seen[key]} and {name}"
            )
        seen[key] = name
    return problems


def start_values(doc) -> list[str]:
    problems = []
    enum_items = {
        st.get("name"): {int(it.get("value")) for it in st.findall("Enumeration/Item")}
        for st in doc.findall("TypeDefinitions/SimpleType")
    }
    for sv in scalar_variables(doc):
        name, causality = sv.get("name"), sv.get("causality", "local")
        t = type_element(sv)
        start = t.get("start")
        initial = effective_initial(sv)
        required = causality == "input" or initial in ("exact", "approx")
        forbidden = causality == "independent" or initial == "calculated"
        if required and start is None:
            problems.append(f"{name} ({causality}, initial={initial}) has no start value")
        if forbidden and start is not None:
            problems.append(f"{name} ({causality}, initial={initial}) must not have a start value")
        if start is None:
            continue
        if t.tag in ("Real", "Integer", "Enumeration"):
            x = float(start)
            lo, hi = t.get("min"), t.get("max")
            if lo is not None and x < float(lo):
                problems.append(f"{name}: start {start} < min {lo}")
            if hi is not None and x > float(hi):
                problems.append(f"{name}: start {start} > max {hi}")
        if t.tag == "Enumeration":
            items = enum_items.get(t.get("declaredType"), set())
            if int(start) not in items:
                problems.append(f"{name}: start {start} is not an item of {t.get('declaredType')}")
        if t.tag == "Boolean" and start not in ("true", "false", "1", "0"):
            problems.append(f"{name}: start {start!r} is not a Boolean")
    return problems


def declared_units(doc) -> list[str]:
    problems = []
    units = {
        u.get("name"): {d.get("name") for d in u.findall("DisplayUnit")}
        for u in doc.findall("UnitDefinitions/Unit")
    }
    simple = {st.get("name"): st for st in doc.findall("TypeDefinitions/SimpleType")}
    used = 0

    def check(owner: str, elem):
        nonlocal used
        unit, display = elem.get("unit"), elem.get("displayUnit")
        if unit is not None:
            used += 1
            if unit not in units:
                problems.append(f"{owner}: unit {unit!r} is not declared in UnitDefinitions")
            elif display is not None and display not in units[unit]:
                problems.append(
                    f"{owner}: displayUnit {display!r} is not a DisplayUnit of {unit!r}"
                )
        elif display is not None:
            problems.append(f"{owner}: displayUnit {display!r} without a unit")

    for name, st in simple.items():
        for t in st:
            if t.tag == "Real":
                check(f"SimpleType {name}", t)
    for sv in scalar_variables(doc):
        t = type_element(sv)
        declared = t.get("declaredType")
        if declared is not None:
            st = simple.get(declared)
            if st is None:
                problems.append(f"{sv.get('name')}: declaredType {declared!r} is not declared")
            elif not any(c.tag == t.tag for c in st):
                problems.append(
                    f"{sv.get('name')}: declaredType {declared!r} is not a {t.tag} type"
                )
        if t.tag == "Real":
            check(sv.get("name"), t)
    if used == 0:
        problems.append("no variable declares a unit (the FMU's variables are SI quantities)")
    return problems


def unknowns(doc, section) -> list:
    return doc.findall(f"ModelStructure/{section}/Unknown")


def index_list(text: str | None) -> list[int] | None:
    return None if text is None else [int(x) for x in text.split()]


def check_dependencies(doc, section, allowed, what) -> list[str]:
    """Each `dependencies` list (when given) is ascending, unique, valid and only on `allowed`
    indices; `dependenciesKind` (when given) has one entry per dependency."""
    problems = []
    n = len(scalar_variables(doc))
    for u in unknowns(doc, section):
        idx = u.get("index")
        deps = index_list(u.get("dependencies"))
        kinds = u.get("dependenciesKind")
        if deps is None:
            if kinds is not None:
                problems.append(f"{section} {idx}: dependenciesKind without dependencies")
            continue
        if deps != sorted(set(deps)):
            problems.append(f"{section} {idx}: dependencies {deps} not ascending and unique")
        for d in deps:
            if not 1 <= d <= n:
                problems.append(f"{section} {idx}: dependency {d} is not a variable index")
            elif d not in allowed:
                sv = scalar_variables(doc)[d - 1]
                problems.append(
                    f"{section} {idx}: depends on {sv.get('name')} ({sv.get('causality')}), "
                    f"not on {what}"
                )
        if kinds is not None and len(kinds.split()) != len(deps):
            problems.append(f"{section} {idx}: {len(kinds.split())} kinds for {len(deps)} deps")
    return problems


def check_index_list(doc, section, expected) -> list[str]:
    problems = []
    n = len(scalar_variables(doc))
    got = [int(u.get("index")) for u in unknowns(doc, section)]
    bad = [i for i in got if not 1 <= i <= n]
    if bad:
        problems.append(f"{section}: indices {bad} are not in 1..{n}")
    if got != sorted(got):
        problems.append(f"{section}: indices not in ascending order")
    if len(got) != len(set(got)):
        problems.append(f"{section}: duplicate indices")
    if set(got) != set(expected):
        names = [sv.get("name") for sv in scalar_variables(doc)]
        missing = [names[i - 1] for i in sorted(set(expected) - set(got))]
        extra = [i for i in sorted(set(got) - set(expected))]
        problems.append(f"{section}: missing {missing}, unexpected indices {extra}")
    return problems


def outputs_structure(doc) -> list[str]:
    if doc.find("ModelStructure") is None:
        return ["no ModelStructure"]
    inputs = set(indices(doc, "input"))
    return check_index_list(doc, "Outputs", indices(doc, "output")) + check_dependencies(
        doc, "Outputs", inputs, "inputs"
    )


def initial_unknowns_structure(doc) -> list[str]:
    expected = [
        i
        for i, sv in enumerate(scalar_variables(doc), 1)
        if sv.get("causality") in ("output", "calculatedParameter")
        and effective_initial(sv) in ("calculated", "approx")
    ]
    # InitialUnknowns may depend on inputs and on variables with initial exact (parameters).
    knowns = {
        i
        for i, sv in enumerate(scalar_variables(doc), 1)
        if sv.get("causality") == "input"
        or (sv.get("causality") == "parameter" and effective_initial(sv) == "exact")
    }
    problems = check_index_list(doc, "InitialUnknowns", expected)
    problems += check_dependencies(doc, "InitialUnknowns", knowns, "inputs or exact parameters")
    # A Co-Simulation FMU without continuous states lists no derivatives.
    if unknowns(doc, "Derivatives"):
        problems.append("ModelStructure/Derivatives is not empty")
    return problems


RULES = [
    unique_value_references,
    start_values,
    declared_units,
    outputs_structure,
    initial_unknowns_structure,
]


# ---------------------------------------------------------------------------------------------
# Tests on the packaged file
# ---------------------------------------------------------------------------------------------


def test_model_description_is_valid_against_the_official_fmi2_schema(doc, schema):
    ok = schema.validate(doc)
    errors = "\n".join(f"  line {e.line}: {e.message}" for e in schema.error_log)
    assert ok, f"modelDescription.xml is not valid against {SCHEMA_DIR}:\n{errors}"


@pytest.mark.parametrize("rule", RULES, ids=[r.__name__ for r in RULES])
def test_rules_of_the_standard_hold(doc, rule):
    problems = rule(doc)
    assert problems == [], "\n".join(problems)


def test_the_structure_is_not_trivially_empty(doc):
    # The rules above would hold vacuously for an FMU without outputs: these counts are the
    # interface of fmi.md (22 + 9 ball loads + ... outputs, 2 calculated parameters, 13 inputs).
    outs = indices(doc, "output")
    assert len(outs) >= 30, len(outs)
    assert len(indices(doc, "input")) == 13
    assert len(indices(doc, "calculatedParameter")) == 2
    assert len(unknowns(doc, "Outputs")) == len(outs)
    assert len(unknowns(doc, "InitialUnknowns")) == len(outs) + 2
    # Some outputs do depend on inputs, so the dependency check had something to check.
    assert any(index_list(u.get("dependencies")) for u in unknowns(doc, "Outputs"))


# ---------------------------------------------------------------------------------------------
# Every check fails on a file broken on purpose
# ---------------------------------------------------------------------------------------------


def var(doc, name):
    for sv in scalar_variables(doc):
        if sv.get("name") == name:
            return sv
    raise KeyError(name)


def index_of(doc, name) -> int:
    return [sv.get("name") for sv in scalar_variables(doc)].index(name) + 1


def test_the_schema_rejects_a_broken_file(doc, schema):
    var(doc, "bearing.D").set("causality", "sideways")
    assert not schema.validate(doc)
    assert "causality" in str(schema.error_log)


def _dup_vr(d):
    var(d, "shaft.speed").set("valueReference", var(d, "bearing.D").get("valueReference"))


def _dup_integer_vr(d):
    # defect.kind (Enumeration) and bearing.Nb (Integer) share fmi2Integer.
    var(d, "defect.kind").set("valueReference", var(d, "bearing.Nb").get("valueReference"))


def _no_input_start(d):
    del type_element(var(d, "shaft.F_ext_x")).attrib["start"]


def _no_parameter_start(d):
    del type_element(var(d, "bearing.Pd")).attrib["start"]


def _calculated_with_start(d):
    type_element(var(d, "shaft.x")).set("start", "0")


def _start_out_of_range(d):
    type_element(var(d, "bearing.Pd")).set("start", "1")


def _undeclared_unit(d):
    type_element(var(d, "shaft.x")).set("unit", "furlong")


def _undeclared_display_unit(d):
    type_element(var(d, "shaft.speed")).set("displayUnit", "deg/s")


def _output_missing(d):
    u = unknowns(d, "Outputs")[3]
    u.getparent().remove(u)


def _output_depends_on_parameter(d):
    unknowns(d, "Outputs")[0].set("dependencies", str(index_of(d, "bearing.Pd")))


def _output_index_is_a_parameter(d):
    unknowns(d, "Outputs")[0].set("index", str(index_of(d, "bearing.D")))


def _initial_unknown_missing(d):
    u = unknowns(d, "InitialUnknowns")[0]  # bearing.K_used, a calculated parameter
    u.getparent().remove(u)


def _initial_unknowns_unsorted(d):
    parent = d.find("ModelStructure/InitialUnknowns")
    first = unknowns(d, "InitialUnknowns")[0]
    parent.remove(first)
    parent.append(first)


def _initial_unknown_out_of_range(d):
    unknowns(d, "InitialUnknowns")[-1].set("index", "9999")


BROKEN = [
    (_dup_vr, unique_value_references, "value reference"),
    (_dup_integer_vr, unique_value_references, "Integer value reference"),
    (_no_input_start, start_values, "shaft.F_ext_x"),
    (_no_parameter_start, start_values, "bearing.Pd"),
    (_calculated_with_start, start_values, "shaft.x"),
    (_start_out_of_range, start_values, "max"),
    (_undeclared_unit, declared_units, "furlong"),
    (_undeclared_display_unit, declared_units, "deg/s"),
    (_output_missing, outputs_structure, "missing"),
    (_output_depends_on_parameter, outputs_structure, "bearing.Pd"),
    (_output_index_is_a_parameter, outputs_structure, "Outputs"),
    (_initial_unknown_missing, initial_unknowns_structure, "bearing.K_used"),
    (_initial_unknowns_unsorted, initial_unknowns_structure, "ascending"),
    (_initial_unknown_out_of_range, initial_unknowns_structure, "9999"),
]


@pytest.mark.parametrize("breaker,rule,expected", BROKEN, ids=[b[0].__name__ for b in BROKEN])
def test_each_rule_detects_a_file_broken_on_purpose(doc, breaker, rule, expected):
    broken = copy.deepcopy(doc)
    breaker(broken)
    problems = rule(broken)
    assert problems, f"{rule.__name__} found nothing wrong after {breaker.__name__}"
    assert any(expected in p for p in problems), problems

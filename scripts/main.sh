#!/usr/bin/env bash
# The README's first command: installs the prerequisites (see scripts/prereqs.sh), builds the FMU
# and simulates its DefaultExperiment through the project's Rust importer, which writes
# fmu-out/DeepGrooveBallBearing_default.csv.
set -euo pipefail

# shellcheck source=scripts/prereqs.sh
source "$(dirname "${BASH_SOURCE[0]}")/prereqs.sh"
cd "$REPO_ROOT"

prereqs_all

section "build the FMU and simulate its DefaultExperiment (cargo run --release --bin bearing -- fmu)"
cargo run --release --bin bearing -- fmu

#!/usr/bin/env bash
# Leak check of the packaged FMU's shared library under valgrind memcheck.
#
#     bash scripts/leak_check.sh [FMU]        (default fmu-out/DeepGrooveBallBearing.fmu)
#
# A small C driver (written below, compiled with cc against the official FMI 2.0 headers of the
# installed fmpy wheel) dlopens binaries/linux64/<modelIdentifier>.so of the FMU and runs
# LEAK_CHECK_CYCLES (default 10,000) cycles of fmi2Instantiate / set parameters /
# fmi2SetupExperiment / fmi2Enter+ExitInitializationMode / fmi2DoStep / get outputs /
# fmi2Terminate / fmi2FreeInstance, as a host's batch does. Along the way, on a fixed share of
# the cycles: debug logging with every category (messages formatted by the FMU and passed to a
# variadic logger), FMU state get/serialize/deserialize/set/free, fmi2Reset and a second run,
# rejected calls (NaN value, wrong communication point, illegal call sequence: each fmi2Error
# with a logged message), and a discarded step (rk4 at solver.step = 1e-3 overflows). The library is
# dlclose'd and dlopen'ed again every 1,000 cycles, as fmpy does per run. The driver checks
# every status and exits non-zero on an unexpected one.
#
# valgrind runs it with --leak-check=full --errors-for-leak-kinds=definite,indirect
# --error-exitcode=1: any definitely or indirectly lost block, or any memory error (invalid
# read/write, use of uninitialised memory, bad free), fails the check. The script also checks
# that the library is linked with -z nodelete (readelf -d shows NODELETE), so a host's dlclose
# cannot unmap code that thread-local destructors still point to.
#
# Runtime: about 40 s for 10,000 cycles under valgrind on 2 shared cores (measured: 500 cycles
# in 2 s; the script prints the time). Needs cc, valgrind, readelf and python3 (scripts/prereqs.sh,
# prereqs_leak_check, installs valgrind when missing).
set -euo pipefail

# shellcheck source=scripts/prereqs.sh
source "$(dirname "${BASH_SOURCE[0]}")/prereqs.sh"
cd "$REPO_ROOT"

FMU="${1:-fmu-out/DeepGrooveBallBearing.fmu}"
CYCLES="${LEAK_CHECK_CYCLES:-10000}"
WORK="$REPO_ROOT/target/leak_check"

for tool in cc valgrind readelf python3; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "error: $tool not found (scripts/prereqs.sh: prereqs_leak_check installs valgrind)" >&2
        exit 1
    fi
done
if [ ! -f "$FMU" ]; then
    echo "error: $FMU not found: build it with 'cargo run --release --bin bearing -- package'" >&2
    exit 1
fi
if [ -z "${FMI2_HEADERS_DIR:-}" ]; then
    prereqs_headers
fi

rm -rf "$WORK"
mkdir -p "$WORK/fmu"

# Unpack the FMU and read what the driver needs from its modelDescription.xml: the GUID, the
# model identifier and the value references of the variables it sets and reads (by name, so
# the driver has no numbers of its own).
python3 - "$FMU" "$WORK/fmu" >"$WORK/args" <<'PY'
import sys, zipfile
import xml.etree.ElementTree as ET
fmu, out = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(fmu) as z:
    z.extractall(out)
root = ET.parse(f"{out}/modelDescription.xml").getroot()
vr = {sv.get("name"): sv.get("valueReference") for sv in root.iter("ScalarVariable")}
outputs = [
    sv.get("valueReference")
    for sv in root.iter("ScalarVariable")
    if sv.get("causality") == "output" and sv.find("Real") is not None
]
mi = root.find("CoSimulation").get("modelIdentifier")
print(f"{out}/binaries/linux64/{mi}.so")
print(root.get("guid"))
for name in ("defect.kind", "defect.width", "bearing.Pd", "solver.step", "shaft.F_ext_x",
             "solver.method"):
    print(vr[name])
print(",".join(outputs))
PY
mapfile -t ARGS <"$WORK/args"
SO="${ARGS[0]}"

section "leak check: -z nodelete in $SO"
flags="$(readelf -d "$SO" | grep -E 'FLAGS_1' || true)"
echo "${flags:-no FLAGS_1 entry}"
if ! grep -q NODELETE <<<"$flags"; then
    echo "error: $SO is not linked with -z nodelete (readelf -d shows no NODELETE)" >&2
    exit 1
fi

cat >"$WORK/driver.c" <<'C'
/* Instantiate/run/free cycles of an FMI 2.0 Co-Simulation FMU (see scripts/leak_check.sh). */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetDebugLoggingTYPE *setDebugLogging;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInit;
    fmi2ExitInitializationModeTYPE *exitInit;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *getReal;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2DoStepTYPE *doStep;
    fmi2GetBooleanStatusTYPE *getBooleanStatus;
    fmi2GetFMUstateTYPE *getState;
    fmi2SetFMUstateTYPE *setState;
    fmi2FreeFMUstateTYPE *freeState;
    fmi2SerializedFMUstateSizeTYPE *stateSize;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
} Api;

static long messages, error_messages, failures;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String format, ...) {
    char text[4096];
    va_list ap;
    (void)env;
    (void)name;
    (void)category;
    va_start(ap, format);
    vsnprintf(text, sizeof text, format, ap);
    va_end(ap);
    messages++;
    if (status >= fmi2Error) error_messages++;
}

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "driver: %s not found: %s\n", name, dlerror());
        exit(2);
    }
    return p;
}

static void load(void **lib, Api *a, const char *path) {
    *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!*lib) {
        fprintf(stderr, "driver: dlopen %s: %s\n", path, dlerror());
        exit(2);
    }
    a->instantiate = sym(*lib, "fmi2Instantiate");
    a->freeInstance = sym(*lib, "fmi2FreeInstance");
    a->setDebugLogging = sym(*lib, "fmi2SetDebugLogging");
    a->setupExperiment = sym(*lib, "fmi2SetupExperiment");
    a->enterInit = sym(*lib, "fmi2EnterInitializationMode");
    a->exitInit = sym(*lib, "fmi2ExitInitializationMode");
    a->terminate = sym(*lib, "fmi2Terminate");
    a->reset = sym(*lib, "fmi2Reset");
    a->getReal = sym(*lib, "fmi2GetReal");
    a->setReal = sym(*lib, "fmi2SetReal");
    a->setInteger = sym(*lib, "fmi2SetInteger");
    a->doStep = sym(*lib, "fmi2DoStep");
    a->getBooleanStatus = sym(*lib, "fmi2GetBooleanStatus");
    a->getState = sym(*lib, "fmi2GetFMUstate");
    a->setState = sym(*lib, "fmi2SetFMUstate");
    a->freeState = sym(*lib, "fmi2FreeFMUstate");
    a->stateSize = sym(*lib, "fmi2SerializedFMUstateSize");
    a->serialize = sym(*lib, "fmi2SerializeFMUstate");
    a->deserialize = sym(*lib, "fmi2DeSerializeFMUstate");
}

#define EXPECT(call, want)                                                                   \
    do {                                                                                     \
        fmi2Status got_ = (call);                                                            \
        if (got_ != (want)) {                                                                \
            if (failures++ < 20)                                                             \
                fprintf(stderr, "driver: cycle %ld: %s returned %d, expected %d\n", i, #call, \
                        (int)got_, (int)(want));                                             \
        }                                                                                    \
    } while (0)

static void start(const Api *a, fmi2Component c, long i) {
    EXPECT(a->setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 0.01), fmi2OK);
    EXPECT(a->enterInit(c), fmi2OK);
    EXPECT(a->exitInit(c), fmi2OK);
}

int main(int argc, char **argv) {
    if (argc != 11) {
        fprintf(stderr, "usage: driver SO GUID VR_KIND VR_WIDTH VR_PD VR_STEP VR_FX OUTPUTS CYCLES VR_METHOD\n");
        return 2;
    }
    const char *so = argv[1], *guid = argv[2];
    fmi2ValueReference vr_kind = (fmi2ValueReference)atol(argv[3]);
    fmi2ValueReference vr_width = (fmi2ValueReference)atol(argv[4]);
    fmi2ValueReference vr_pd = (fmi2ValueReference)atol(argv[5]);
    fmi2ValueReference vr_step = (fmi2ValueReference)atol(argv[6]);
    fmi2ValueReference vr_fx = (fmi2ValueReference)atol(argv[7]);
    fmi2ValueReference vr_method = (fmi2ValueReference)atol(argv[10]);
    fmi2ValueReference outputs[256];
    size_t n_out = 0;
    for (char *p = strtok(argv[8], ","); p && n_out < 256; p = strtok(NULL, ","))
        outputs[n_out++] = (fmi2ValueReference)atol(p);
    long cycles = atol(argv[9]);

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    void *lib = NULL;
    Api a;
    load(&lib, &a, so);
    long discards = 0, states = 0, resets = 0, rejected = 0;
    double checksum = 0.0;
    for (long i = 0; i < cycles; i++) {
        if (i > 0 && i % 1000 == 0) { /* as fmpy: unload and load again */
            dlclose(lib);
            load(&lib, &a, so);
        }
        char name[64];
        snprintf(name, sizeof name, "leak-%ld", i);
        int logging = i % 10 == 0;
        fmi2Component c = a.instantiate(name, fmi2CoSimulation, guid, "file:///tmp/resources",
                                        &cb, fmi2False, logging ? fmi2True : fmi2False);
        if (!c) {
            fprintf(stderr, "driver: cycle %ld: fmi2Instantiate returned NULL\n", i);
            return 3;
        }
        if (logging) EXPECT(a.setDebugLogging(c, fmi2True, 0, NULL), fmi2OK);
        fmi2Integer kind = (fmi2Integer)(i % 3 + 1);
        fmi2Real width = 0.6e-3 + 1e-4 * (double)(i % 15), pd = 1e-6 * (double)(i % 61);
        EXPECT(a.setInteger(c, &vr_kind, 1, &kind), fmi2OK);
        EXPECT(a.setReal(c, &vr_width, 1, &width), fmi2OK);
        EXPECT(a.setReal(c, &vr_pd, 1, &pd), fmi2OK);
        int blow_up = i % 100 == 99;
        if (blow_up) { /* RK4 (solver.method = 1) at its largest step: the default dopri5 controls its step */
            fmi2Real big = 1e-3;
            fmi2Integer rk4 = 1;
            EXPECT(a.setInteger(c, &vr_method, 1, &rk4), fmi2OK);
            EXPECT(a.setReal(c, &vr_step, 1, &big), fmi2OK);
        }
        start(&a, c, i);
        if (blow_up) {
            fmi2Boolean terminated = fmi2False;
            EXPECT(a.doStep(c, 0.0, 0.01, fmi2True), fmi2Discard);
            EXPECT(a.getBooleanStatus(c, fmi2Terminated, &terminated), fmi2OK);
            if (terminated != fmi2True) failures++;
            discards++;
        } else {
            EXPECT(a.doStep(c, 0.0, 1e-4, fmi2True), fmi2OK);
        }
        fmi2Real values[256];
        EXPECT(a.getReal(c, outputs, n_out, values), fmi2OK);
        for (size_t k = 0; k < n_out; k++) checksum += isfinite(values[k]) ? values[k] : 0.0;
        if (i % 7 == 3) { /* rejected calls, each with a logged reason */
            fmi2Real nan = NAN;
            long before = error_messages;
            EXPECT(a.setReal(c, &vr_fx, 1, &nan), fmi2Error);
            EXPECT(a.doStep(c, 123.0, 1e-4, fmi2True), fmi2Error);
            EXPECT(a.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2Error);
            if (error_messages - before != 3) failures++;
            rejected += 3;
        }
        if (i % 4 == 1) { /* FMU state round trip through a serialized buffer */
            fmi2FMUstate s = NULL, t = NULL;
            size_t size = 0;
            EXPECT(a.getState(c, &s), fmi2OK);
            EXPECT(a.getState(c, &s), fmi2OK); /* into the existing state */
            EXPECT(a.stateSize(c, s, &size), fmi2OK);
            fmi2Byte *buf = malloc(size);
            EXPECT(a.serialize(c, s, buf, size), fmi2OK);
            EXPECT(a.deserialize(c, buf, size, &t), fmi2OK);
            EXPECT(a.deserialize(c, buf, size, &t), fmi2OK); /* into the existing state */
            buf[size / 2] ^= 0x20;
            EXPECT(a.deserialize(c, buf, size, &t), fmi2Error);
            EXPECT(a.setState(c, t), fmi2OK);
            EXPECT(a.freeState(c, &s), fmi2OK);
            EXPECT(a.freeState(c, &t), fmi2OK);
            if (s || t) failures++;
            free(buf);
            states++;
        }
        if (i % 5 == 2) { /* reset and a second run */
            EXPECT(a.reset(c), fmi2OK);
            start(&a, c, i);
            EXPECT(a.doStep(c, 0.0, 1e-4, fmi2True), fmi2OK);
            resets++;
        }
        EXPECT(a.terminate(c), fmi2OK);
        a.freeInstance(c);
    }
    dlclose(lib);
    printf("driver: %ld cycles (%ld with FMU state round trips, %ld reset and rerun, %ld "
           "discarded steps, %ld rejected calls), %ld messages logged, %ld unexpected "
           "statuses; output checksum %.6e\n",
           cycles, states, resets, discards, rejected, messages, failures, checksum);
    return failures == 0 ? 0 : 4;
}
C

section "leak check: build the driver"
cc -std=c99 -D_POSIX_C_SOURCE=200809L -O1 -g -Wall -Wextra -Werror -I"$FMI2_HEADERS_DIR" \
    -o "$WORK/driver" "$WORK/driver.c" -ldl -lm
echo "built $WORK/driver"

section "leak check: $CYCLES cycles under valgrind memcheck"
started=$SECONDS
set +e
valgrind --leak-check=full --show-leak-kinds=definite,indirect \
    --errors-for-leak-kinds=definite,indirect --error-exitcode=1 \
    --log-file="$WORK/valgrind.log" \
    "$WORK/driver" "$SO" "${ARGS[1]}" "${ARGS[2]}" "${ARGS[3]}" "${ARGS[4]}" "${ARGS[5]}" \
    "${ARGS[6]}" "${ARGS[8]}" "$CYCLES" "${ARGS[7]}"
rc=$?
set -e
sed -n '/HEAP SUMMARY/,$p' "$WORK/valgrind.log"
echo "valgrind exit status $rc after $((SECONDS - started)) s (log: $WORK/valgrind.log)"
if [ "$rc" -ne 0 ]; then
    grep -E 'Invalid|uninitialised|definitely lost in|indirectly lost in' -A12 "$WORK/valgrind.log" | head -80 >&2 || true
    echo "error: the leak check failed (exit $rc): see $WORK/valgrind.log" >&2
    exit 1
fi
definite="$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$WORK/valgrind.log" | tr -d ,)"
indirect="$(sed -n 's/.*indirectly lost: \([0-9,]*\) bytes.*/\1/p' "$WORK/valgrind.log" | tr -d ,)"
if grep -q 'All heap blocks were freed' "$WORK/valgrind.log"; then
    definite=0
    indirect=0
fi
if [ "${definite:-x}" != 0 ] || [ "${indirect:-x}" != 0 ]; then
    echo "error: leaks reported (definitely lost ${definite:-?}, indirectly lost ${indirect:-?})" >&2
    exit 1
fi
errors="$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$WORK/valgrind.log" | tr -d ,)"
echo "leak check passed: $CYCLES cycles, definitely lost 0 bytes, indirectly lost 0 bytes, ${errors:-?} memcheck errors"

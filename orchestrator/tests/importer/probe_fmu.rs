//! The Probe FMU: a C FMU whose behaviour is known by construction, compiled here with gcc. It
//! counts its calls, reads a resource file through the resource URI it was given, logs long
//! printf-style messages and returns Warning/Discard/Error on demand.

use std::ffi::c_ulong;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use fopid_importer::Fmu;

/// Compiles C source into a shared library with gcc.
fn compile_shared(source: &str, output: &Path, defines: &[&str]) {
    let dir = output.parent().unwrap();
    std::fs::create_dir_all(dir).unwrap();
    let c_file = dir.join("fixture.c");
    std::fs::write(&c_file, source).unwrap();
    let mut cmd = Command::new("gcc");
    cmd.args([
        "-shared",
        "-fPIC",
        "-O1",
        "-Wall",
        "-Werror",
        "-fvisibility=hidden",
        "-o",
    ])
    .arg(output)
    .arg(&c_file)
    .arg("-lm");
    for d in defines {
        cmd.arg(format!("-D{d}"));
    }
    fopid_test_support::run_ok(
        &mut cmd,
        "gcc",
        "gcc must be installed to build the test FMUs",
    );
    std::fs::remove_file(&c_file).unwrap();
}

/// The GUID of the Probe FMU, in its model description and compiled into its library.
pub(crate) const PROBE_GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

/// The C source of the Probe FMU (`"GUID"` stands for [`PROBE_GUID`]).
const PROBE_C: &str = r#"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef int fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))

/* instantiated, terminated, freed, fmi2SetReal calls (all instances of this library) */
EXPORT unsigned long probe_counters[4];

typedef struct {
    const fmi2CallbackFunctions *cb;
    char name[256];
    double x, in, k, time;
    int log_length, flag;
    char resource_location[4096];
    char resource_text[256];
    char label[256];
} Probe;

#define LOG(p, status, ...) (p)->cb->logger((p)->cb->componentEnvironment, (p)->name, status, "logAll", __VA_ARGS__)

static int hex(int c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Reads <resources>/hello.txt, decoding the percent-encoded file:// URI by RFC 3986. */
static void read_resource(Probe *p, const char *uri) {
    char path[4096];
    size_t n = 0;
    if (strncmp(uri, "file://", 7) != 0) { snprintf(p->resource_text, sizeof p->resource_text, "(not a file URI)"); return; }
    for (const char *s = uri + 7; *s && n + 1 < sizeof path; s++) {
        if (*s == '%' && hex(s[1]) >= 0 && hex(s[2]) >= 0) { path[n++] = (char)(hex(s[1]) * 16 + hex(s[2])); s += 2; }
        else path[n++] = *s;
    }
    path[n] = 0;
    strncat(path, "/hello.txt", sizeof path - strlen(path) - 1);
    FILE *f = fopen(path, "r");
    if (!f) { snprintf(p->resource_text, sizeof p->resource_text, "(cannot open %.200s)", path); return; }
    size_t got = fread(p->resource_text, 1, sizeof p->resource_text - 1, f);
    p->resource_text[got] = 0;
    fclose(f);
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats; return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)visible;
    if (!cb || !cb->logger || !cb->allocateMemory || !cb->freeMemory || !name || !guid || !resources) return NULL;
    if (type != fmi2CoSimulation) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logAll", "fmuType %d is not fmi2CoSimulation", (int)type);
        return NULL;
    }
    if (strcmp(guid, "GUID") != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logAll", "wrong guid %s", guid);
        return NULL;
    }
    Probe *p = cb->allocateMemory(1, sizeof(Probe));
    if (!p) return NULL;
    p->cb = cb;
    strncpy(p->name, name, sizeof p->name - 1);
    strncpy(p->resource_location, resources, sizeof p->resource_location - 1);
    read_resource(p, resources);
    p->k = 1.0;
    probe_counters[0]++;
    if (loggingOn) LOG(p, fmi2OK, "instantiated '%s' with resources at %s", name, resources);
    return p;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    Probe *p = c;
    if (!p) return;
    probe_counters[2]++;
    p->cb->freeMemory(p);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) {
    Probe *p = c; (void)td; (void)tol; (void)sd; (void)t1; p->time = t0; return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; probe_counters[1]++; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Probe *p = c; p->x = 0; p->in = 0; p->k = 1; p->time = 0; return fmi2OK;
}

#define UNKNOWN(vr) do { LOG(p, fmi2Error, "unknown value reference %u", (vr)); return fmi2Error; } while (0)

/* A getter of TYPE: each value reference is looked up in CASES (`case VR: v[i] = ...; break;`). */
#define GETTER(NAME, TYPE, CASES) \
EXPORT fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t n, TYPE v[]) { \
    Probe *p = c; \
    for (size_t i = 0; i < n; i++) { \
        switch (vr[i]) { CASES default: UNKNOWN(vr[i]); } \
    } \
    return fmi2OK; \
}

GETTER(fmi2GetReal, fmi2Real, case 0: v[i] = p->x; break; case 1: v[i] = p->in; break; case 2: v[i] = p->k; break;)
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Probe *p = c;
    fmi2Status status = fmi2OK;
    probe_counters[3]++;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 1: p->in = v[i]; break;
        case 2:
            p->k = v[i];
            if (v[i] < 0) { LOG(p, fmi2Warning, "k = %g is negative: the integrator runs backwards", v[i]); status = fmi2Warning; }
            break;
        default: UNKNOWN(vr[i]);
        }
    }
    return status;
}
GETTER(fmi2GetInteger, fmi2Integer, case 3: v[i] = (int)probe_counters[3]; break; case 7: v[i] = p->log_length; break;)
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 7 || v[i] < 0) UNKNOWN(vr[i]);
        p->log_length = v[i];
        char *text = malloc((size_t)v[i] + 1);
        if (!text) return fmi2Error;
        for (int j = 0; j < v[i]; j++) text[j] = (char)('a' + j % 26);
        text[v[i]] = 0;
        LOG(p, fmi2OK, "long message: %s (%d characters, %.3f)", text, v[i], 0.5);
        free(text);
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) { if (vr[i] != 6) UNKNOWN(vr[i]); v[i] = p->flag; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) { if (vr[i] != 6) UNKNOWN(vr[i]); p->flag = v[i] ? 7 : 0; /* any non-zero is true */ }
    return fmi2OK;
}
GETTER(fmi2GetString, fmi2String, case 4: v[i] = p->resource_text; break; case 5: v[i] = p->resource_location; break; case 8: v[i] = p->label; break;)
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) { if (vr[i] != 8) UNKNOWN(vr[i]); snprintf(p->label, sizeof p->label, "%s", v[i]); }
    return fmi2OK;
}

#define STATE_SIZE (4 + 3 * sizeof(double))
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    Probe *p = c;
    double *d = *s ? *s : p->cb->allocateMemory(3, sizeof(double));
    d[0] = p->x; d[1] = p->in; d[2] = p->k; *s = d; return fmi2OK;
}
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    Probe *p = c; double *d = s; p->x = d[0]; p->in = d[1]; p->k = d[2]; return fmi2OK;
}
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    Probe *p = c; p->cb->freeMemory(*s); *s = NULL; return fmi2OK;
}
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)c; (void)s; *size = STATE_SIZE; return fmi2OK;
}
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t size) {
    Probe *p = c;
    if (size != STATE_SIZE) { LOG(p, fmi2Error, "serialize: buffer of %zu bytes", size); return fmi2Error; }
    memcpy(b, "PRB1", 4); memcpy(b + 4, s, 3 * sizeof(double)); return fmi2OK;
}
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size, fmi2FMUstate *s) {
    Probe *p = c;
    if (size != STATE_SIZE || memcmp(b, "PRB1", 4) != 0) {
        LOG(p, fmi2Error, "bad serialized state of %zu bytes", size); return fmi2Error;
    }
    double *d = *s ? *s : p->cb->allocateMemory(3, sizeof(double));
    memcpy(d, b + 4, 3 * sizeof(double)); *s = d; return fmi2OK;
}
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
        const fmi2ValueReference z[], size_t nz, const fmi2Real dz[], fmi2Real du[]) {
    Probe *p = c; (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)du;
    LOG(p, fmi2Error, "fmi2GetDirectionalDerivative is not supported"); return fmi2Error;
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
        const fmi2Integer o[], const fmi2Real v[]) {
    Probe *p = c; (void)vr; (void)n; (void)o; (void)v;
    LOG(p, fmi2Error, "fmi2SetRealInputDerivatives is not supported"); return fmi2Error;
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
        const fmi2Integer o[], fmi2Real v[]) {
    Probe *p = c; (void)vr; (void)n; (void)o; (void)v;
    LOG(p, fmi2Error, "fmi2GetRealOutputDerivatives is not supported"); return fmi2Error;
}

#ifndef PROBE_OMIT_SOME
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Probe *p = c; (void)noSetPrior;
    if (!(h > 0)) { LOG(p, fmi2Error, "communication step size must be > 0, got %g", h); return fmi2Error; }
    if (h > 1.0) { LOG(p, fmi2Discard, "step size %g too large, stopped at t = %g", h, t); return fmi2Discard; }
    p->x += p->k * p->in * h;
    p->time = t + h;
    return fmi2OK;
}
#endif
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, fmi2StatusKind k, fmi2Status *v) { (void)c; (void)k; *v = fmi2OK; return fmi2OK; }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, fmi2StatusKind k, fmi2Real *v) {
    Probe *p = c; if (k != 2) return fmi2Discard; *v = p->time; return fmi2OK;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, fmi2StatusKind k, fmi2Integer *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
#ifndef PROBE_OMIT_SOME
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, fmi2StatusKind k, fmi2Boolean *v) { (void)c; (void)k; *v = 0; return fmi2OK; }
#endif
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, fmi2StatusKind k, fmi2String *v) { (void)c; (void)k; *v = ""; return fmi2OK; }
"#;

/// The model description of the Probe FMU; vendor elements and attributes are there on purpose
/// (the parser must ignore them).
pub(crate) fn probe_model_description(fmi_version: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="{fmi_version}" modelName="Probe" guid="{PROBE_GUID}"
    generationTool="fopid importer tests" vendor:extra="ignored" xmlns:vendor="urn:x">
  <CoSimulation modelIdentifier="Probe" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="true" vendorFlag="1">
    <SourceFiles><File name="probe.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit></UnitDefinitions>
  <LogCategories><Category name="logAll"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <VendorAnnotations><Tool name="x"><Deep><Deeper a="1"/></Deep></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="in" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="tunable"><Real start="1"/>
      <Annotations><Tool name="y"/></Annotations></ScalarVariable>
    <ScalarVariable name="set_real_calls" valueReference="3" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="resource_text" valueReference="4" causality="output" variability="constant"><String start=""/></ScalarVariable>
    <ScalarVariable name="resource_location" valueReference="5" causality="output" variability="constant"><String start=""/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="6" causality="parameter" variability="tunable"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="log_length" valueReference="7" causality="parameter" variability="tunable"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="8" causality="parameter" variability="tunable"><String start=""/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies="2 3"/><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// Writes an unpacked Probe FMU into `dir` and returns `dir`.
pub(crate) fn make_probe_dir(dir: &Path, defines: &[&str]) -> PathBuf {
    let source = PROBE_C.replace("\"GUID\"", &format!("\"{PROBE_GUID}\""));
    compile_shared(&source, &dir.join("binaries/linux64/Probe.so"), defines);
    std::fs::write(
        dir.join("modelDescription.xml"),
        probe_model_description("2.0"),
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    std::fs::write(dir.join("resources/hello.txt"), "hello from resources").unwrap();
    dir.to_path_buf()
}

/// A Probe FMU built in `tmp/Probe` and zipped into `tmp/Probe.fmu`; returns the archive.
pub(crate) fn probe_archive(tmp: &Path) -> PathBuf {
    let dir = make_probe_dir(&tmp.join("Probe"), &[]);
    let archive = tmp.join("Probe.fmu");
    crate::zip_dir(&dir, &archive);
    archive
}

/// A Probe FMU unpacked into `tmp/Probe` and opened by the importer, and its library's path.
pub(crate) fn probe_in(tmp: &Path) -> (Arc<Fmu>, PathBuf) {
    let dir = make_probe_dir(&tmp.join("Probe"), &[]);
    let so = dir.join("binaries/linux64/Probe.so");
    (Fmu::open(&dir).unwrap(), so)
}

/// Reads `probe_counters` from the Probe library at `so` (dlopen of the same path gives the
/// same, already loaded library): [instantiated, terminated, freed, fmi2SetReal calls].
pub(crate) fn probe_counters(so: &Path) -> [c_ulong; 4] {
    // SAFETY: the Probe library exports `unsigned long probe_counters[4]`; it is read while
    // the library is loaded and no FMU call runs concurrently on it in this test.
    unsafe {
        let library = libloading::Library::new(so).unwrap();
        let counters: libloading::Symbol<'_, *const [c_ulong; 4]> =
            library.get(b"probe_counters\0").unwrap();
        **counters
    }
}

//! Tests of the FMU importer against FMUs made at test time:
//! - our FopidController.fmu (archive and unpacked directory), checked against the analytic
//!   fractional integral of a step, t^λ/Γ(1+λ), and the exact discrete integral for λ = 1;
//! - a third-party FMU built by pythonfmu 0.7.0 (an integrator whose numbers are known exactly);
//! - "Probe", a small C FMU compiled here with gcc, whose behaviour is known by construction:
//!   it reports how often it was called, reads a resource file through the resource URI it was
//!   given, logs long printf-style messages, and returns Warning/Discard/Error on demand;
//! - broken FMUs: zip-slip, absolute and symlink entries, an oversized archive, a missing
//!   symbol, malformed XML, fmiVersion 3.0, a missing linux64 binary.
//!
//! Every fixture is written under a fresh temporary directory.

use std::ffi::c_ulong;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};

use fopid_importer::{
    Causality, FmiError, Fmu, ImportError, OpenOptions, Status, Variability, VariableType,
    file_uri, preload_global,
};

// ---------------------------------------------------------------------------------------------
// helpers

/// The workspace root (the orchestrator's parent directory).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Writes a zip archive with the given (name, bytes) entries, stored uncompressed.
/// The error's message contains every needle.
fn assert_says(err: &impl std::fmt::Display, needles: &[&str]) {
    let text = err.to_string();
    for n in needles {
        assert!(text.contains(n), "{n:?} not in: {text}");
    }
}

fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// Zips a whole directory tree (relative names with '/').
fn zip_dir(dir: &Path, archive: &Path) {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let name = path
                    .strip_prefix(root)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.push((name, std::fs::read(&path).unwrap()));
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, dir, &mut files);
    let entries: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    write_zip(archive, &entries);
}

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
    let result = cmd
        .output()
        .expect("gcc must be installed to build the test FMUs");
    assert!(
        result.status.success(),
        "gcc failed:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    std::fs::remove_file(&c_file).unwrap();
}

/// A `log` logger that keeps every record (target, level, text) for the assertions.
struct Capture(Mutex<Vec<(String, log::Level, String)>>);

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        self.0.lock().unwrap().push((
            record.target().to_string(),
            record.level(),
            record.args().to_string(),
        ));
    }
    fn flush(&self) {}
}

fn capture() -> &'static Capture {
    static CAPTURE: OnceLock<&'static Capture> = OnceLock::new();
    CAPTURE.get_or_init(|| {
        let capture: &'static Capture = Box::leak(Box::new(Capture(Mutex::new(Vec::new()))));
        log::set_logger(capture).expect("no other logger in this test binary");
        log::set_max_level(log::LevelFilter::Trace);
        capture
    })
}

// ---------------------------------------------------------------------------------------------
// the Probe FMU: a C FMU whose behaviour is known by construction

const PROBE_GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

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

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) { case 0: v[i] = p->x; break; case 1: v[i] = p->in; break; case 2: v[i] = p->k; break; default: UNKNOWN(vr[i]); }
    }
    return fmi2OK;
}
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
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) { case 3: v[i] = (int)probe_counters[3]; break; case 7: v[i] = p->log_length; break; default: UNKNOWN(vr[i]); }
    }
    return fmi2OK;
}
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
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Probe *p = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) { case 4: v[i] = p->resource_text; break; case 5: v[i] = p->resource_location; break; case 8: v[i] = p->label; break; default: UNKNOWN(vr[i]); }
    }
    return fmi2OK;
}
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
fn probe_model_description(fmi_version: &str) -> String {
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
fn make_probe_dir(dir: &Path, defines: &[&str]) -> PathBuf {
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

/// Reads `probe_counters` from the Probe library at `so` (dlopen of the same path gives the
/// same, already loaded library): [instantiated, terminated, freed, fmi2SetReal calls].
fn probe_counters(so: &Path) -> [c_ulong; 4] {
    // SAFETY: the Probe library exports `unsigned long probe_counters[4]`; it is read while
    // the library is loaded and no FMU call runs concurrently on it in this test.
    unsafe {
        let library = libloading::Library::new(so).unwrap();
        let counters: libloading::Symbol<'_, *const [c_ulong; 4]> =
            library.get(b"probe_counters\0").unwrap();
        **counters
    }
}

fn start(instance: &mut fopid_importer::Instance) {
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
}

// ---------------------------------------------------------------------------------------------
// (a) our FopidController.fmu

/// Our FMU twice: the archive written by the orchestrator's packager
/// (`package::write_fmu`, deflate-compressed, generated model description) and an unpacked
/// directory laid out here from the checked-in `modelDescription/FopidController.xml` and the
/// cdylib of the `fmu` crate (`package::locate_fmu_library`). Returns (archive, directory).
fn build_fopid_fmu(dir: &Path) -> (PathBuf, PathBuf) {
    let xml = repo_root().join("modelDescription/FopidController.xml");
    let so = fopid_ssp::package::locate_fmu_library().unwrap();
    assert!(
        xml.is_file(),
        "{} is missing (written by the fmu crate)",
        xml.display()
    );
    assert!(
        so.is_file(),
        "{} is missing: build it with `cargo build -p fopid-controller-fmu` (same profile as the tests)",
        so.display()
    );
    let archive = fopid_ssp::package::write_fmu(&dir.join("packaged"), &so).unwrap();
    let unpacked = dir.join("FopidController");
    std::fs::create_dir_all(unpacked.join("binaries/linux64")).unwrap();
    std::fs::copy(&xml, unpacked.join("modelDescription.xml")).unwrap();
    std::fs::copy(&so, unpacked.join("binaries/linux64/FopidController.so")).unwrap();
    (archive, unpacked)
}

/// Γ(1.5) = √π / 2.
const GAMMA_1_5: f64 = 0.886_226_925_452_758;

/// Runs the FOPID FMU with a constant error e = 1 for `steps` steps of 1 ms and returns u at
/// every step (read before the doStep that commits the sample).
fn run_fopid(fmu: &Arc<Fmu>, kp: f64, ki: f64, lambda: f64, steps: usize) -> Vec<f64> {
    let mut c = fmu.instantiate("velocity", false).unwrap();
    let vr = |name: &str| c.value_reference(name).unwrap();
    let (kp_vr, ki_vr, kd_vr, lambda_vr) = (vr("Kp"), vr("Ki"), vr("Kd"), vr("lambda"));
    let (sp, meas, u) = (vr("setpoint"), vr("measurement"), vr("u"));
    c.set_real(&[kp_vr, ki_vr, kd_vr, lambda_vr], &[kp, ki, 0.0, lambda])
        .unwrap();
    start(&mut c);
    let h = 1e-3;
    let mut out = Vec::with_capacity(steps);
    for n in 0..steps {
        c.set_real(&[sp, meas], &[1.0, 0.0]).unwrap();
        let mut value = [0.0];
        c.get_real(&[u], &mut value).unwrap();
        out.push(value[0]);
        c.do_step(n as f64 * h, h, true).unwrap();
    }
    out
}

#[test]
fn fopid_fmu_from_archive_and_directory_matches_the_analytic_integral() {
    let tmp = tempfile::tempdir().unwrap();
    let (archive, directory) = build_fopid_fmu(tmp.path());
    for path in [archive, directory] {
        let fmu = Fmu::open(&path).unwrap();
        let md = fmu.model_description();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(fmu.co_simulation().model_identifier, "FopidController");
        let u = fmu.variable("u").unwrap();
        assert_eq!(
            (u.causality, u.variable_type),
            (Causality::Output, VariableType::Real)
        );
        assert_eq!(
            fmu.variable("Kp").unwrap().variability,
            Variability::Tunable
        );

        // λ = 1: the I-term is an exact running integral of e = 1: each 1 ms sample adds
        // Ki·e·Ts, and after k samples it is within one sample of Ki·e·t.
        let (kp, ki) = (2.0, 3.0);
        let u = run_fopid(&fmu, kp, ki, 1.0, 1000);
        for k in 1..u.len() {
            let increment = u[k] - u[k - 1];
            assert!(
                (increment - ki * 1e-3).abs() < 1e-9,
                "sample {k}: increment {increment}"
            );
            let t = k as f64 * 1e-3;
            assert!(
                (u[k] - (kp + ki * t)).abs() <= ki * 1e-3 * (1.0 + 1e-9),
                "sample {k}: u = {}",
                u[k]
            );
        }

        // λ = 0.5: I^0.5 of a unit step is t^0.5/Γ(1.5) (full-memory GL, default method).
        let u = run_fopid(&fmu, 0.0, 1.0, 0.5, 1001);
        let exact = 1.0f64.sqrt() / GAMMA_1_5;
        let relative = (u[1000] - exact).abs() / exact;
        println!(
            "{}: I^0.5 of a unit step at t = 1 s: {} vs t^0.5/Γ(1.5) = {exact} (relative {relative:.2e})",
            path.display(),
            u[1000]
        );
        assert!(
            relative < 1e-3,
            "I^0.5 at t = 1 s: {} vs {exact} ({relative:e})",
            u[1000]
        );
    }
}

#[test]
fn fopid_fmu_state_round_trip_and_error_messages() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&build_fopid_fmu(tmp.path()).0).unwrap();
    let mut c = fmu.instantiate("azimuth", true).unwrap();
    let (ki, sp, u) = (
        c.value_reference("Ki").unwrap(),
        c.value_reference("setpoint").unwrap(),
        c.value_reference("u").unwrap(),
    );
    c.set_real(&[ki], &[1.0]).unwrap();
    start(&mut c);
    let h = 1e-3;
    let step = |c: &mut fopid_importer::Instance, n: usize| -> f64 {
        c.set_real(&[sp], &[(n as f64 * h).sin()]).unwrap();
        let mut value = [0.0];
        c.get_real(&[u], &mut value).unwrap();
        c.do_step(n as f64 * h, h, false).unwrap();
        value[0]
    };
    for n in 0..200 {
        step(&mut c, n);
    }
    let saved = c.serialize_fmu_state().unwrap();
    let first: Vec<f64> = (200..400).map(|n| step(&mut c, n)).collect();
    c.deserialize_fmu_state(&saved).unwrap();
    let again: Vec<f64> = (200..400).map(|n| step(&mut c, n)).collect();
    assert_eq!(first, again, "a restored run must continue bit-identically");

    // An unknown value reference: fmi2Error, and the FMU's message (naming it) travels with it.
    let err = c.set_real(&[987_654], &[1.0]).unwrap_err();
    assert_eq!(err.status(), Some(Status::Error), "{err}");
    assert_says(&err, &["fmi2SetReal", "987654"]);
    // Garbage state bytes: fmi2Error, never a crash.
    let err = c
        .deserialize_fmu_state(b"definitely not a state")
        .unwrap_err();
    assert!(matches!(err.status(), Some(Status::Error)), "{err}");
}

// ---------------------------------------------------------------------------------------------
// (b) a third-party FMU built by pythonfmu 0.7.0

const PYTHON_SLAVE: &str = r#"
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Integrator(Fmi2Slave):
    """x' = gain * u (exact for u constant over a step), y = 2 * u."""

    author = "fopid importer test"
    description = "integrator test slave"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.x = 0.0
        self.y = 0.0
        self.gain = 1.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Real("gain", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))

    def do_step(self, current_time, step_size):
        self.x += self.gain * self.u * step_size
        self.y = 2.0 * self.u
        if abs(current_time - 0.5) < 1e-9:
            self.log(f"halfway: x = {self.x:.6f} (python side)")
        return True
"#;

/// A program of the tests' venv (pythonfmu 0.7.0 and its Python), built on first use.
fn venv_tool(name: &str) -> PathBuf {
    fopid_test_support::venv_tool(name)
}

/// Builds Integrator.fmu with `pythonfmu build -f Integrator.py --dest DIR`.
fn build_python_fmu(dir: &Path) -> PathBuf {
    let script = dir.join("Integrator.py");
    std::fs::write(&script, PYTHON_SLAVE).unwrap();
    let built = Command::new(venv_tool("pythonfmu"))
        .args(["build", "-f"])
        .arg(&script)
        .arg("--dest")
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        built.status.success(),
        "pythonfmu build failed: {}",
        String::from_utf8_lossy(&built.stderr)
    );
    dir.join("Integrator.fmu")
}

/// `LIBDIR/LDLIBRARY` of the venv's Python: the shared libpython the FMU's binary needs.
fn libpython() -> PathBuf {
    let output = Command::new(venv_tool("python"))
        .args([
            "-c",
            "import sysconfig as s; print(s.get_config_var('LIBDIR') + '/' + s.get_config_var('LDLIBRARY'))",
        ])
        .output()
        .unwrap();
    let path = PathBuf::from(String::from_utf8(output.stdout).unwrap().trim());
    assert!(path.is_file(), "{} (libpython) is missing", path.display());
    path
}

/// Environment variable that turns a re-executed copy of this test binary into the child of
/// [`pythonfmu_fmu_without_libpython_fails_with_advice`].
const NO_PRELOAD_CHILD: &str = "FOPID_IMPORTER_TEST_NO_PRELOAD_FMU";

#[test]
fn pythonfmu_fmu_without_libpython_fails_with_advice() {
    if let Some(archive) = std::env::var_os(NO_PRELOAD_CHILD) {
        // Child process: libpython was never loaded here, so dlopen (RTLD_NOW) must fail on
        // the first Python symbol and the error must say how to fix it.
        let err = Fmu::open(Path::new(&archive)).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, ImportError::Load { .. }), "{text}");
        assert!(
            text.contains("undefined symbol: _Py") || text.contains("undefined symbol: Py"),
            "{text}"
        );
        assert!(text.contains("preload_global"), "{text}");
        println!("child verdict: refused with advice");
        return;
    }
    // Parent: another test of this binary preloads libpython into this process, so the check
    // runs in a fresh copy of the binary with only this test selected.
    let tmp = tempfile::tempdir().unwrap();
    let archive = build_python_fmu(tmp.path());
    let child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "pythonfmu_fmu_without_libpython_fails_with_advice",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(NO_PRELOAD_CHILD, &archive)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&child.stdout);
    assert!(
        child.status.success() && stdout.contains("child verdict: refused with advice"),
        "child failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&child.stderr)
    );
}

#[test]
fn pythonfmu_fmu_loads_and_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = build_python_fmu(tmp.path());
    // The FMU's binary calls into libpython without linking it: load it with RTLD_GLOBAL
    // first (see pythonfmu_fmu_without_libpython_fails_with_advice for what happens if not).
    preload_global(&libpython()).unwrap();

    // pythonfmu copies itself into resources/ and the binary puts resources/ on sys.path, so
    // the embedded interpreter needs neither PYTHONHOME nor PYTHONPATH: its stdlib comes from
    // the libpython's own prefix (LIBDIR/..).
    let fmu = Fmu::open(&archive).unwrap();
    let md = fmu.model_description();
    assert_eq!(md.generation_tool.as_deref(), Some("PythonFMU 0.7.0"));
    assert_eq!(fmu.co_simulation().model_identifier, "Integrator");
    let mut c = fmu.instantiate("integrator", true).unwrap();
    let (u, x, y, gain) = (
        c.value_reference("u").unwrap(),
        c.value_reference("x").unwrap(),
        c.value_reference("y").unwrap(),
        c.value_reference("gain").unwrap(),
    );
    c.set_real(&[gain], &[3.0]).unwrap();
    start(&mut c);
    // Piecewise-constant input u_n = n/100 over steps of h = 0.01: x after N steps is
    // gain·h·Σ u_n = 3·0.01·(N−1)N/200 exactly (up to rounding), y = 2·u of the last step.
    let h = 0.01;
    let n_steps = 100;
    for n in 0..n_steps {
        c.set_real(&[u], &[n as f64 / 100.0]).unwrap();
        c.do_step(n as f64 * h, h, true).unwrap();
    }
    let mut values = [0.0; 2];
    c.get_real(&[x, y], &mut values).unwrap();
    let n = n_steps as f64;
    let expected_x = 3.0 * h * (n - 1.0) * n / 200.0;
    assert!(
        (values[0] - expected_x).abs() < 1e-12,
        "x = {} vs {expected_x}",
        values[0]
    );
    assert!((values[1] - 2.0 * 0.99).abs() < 1e-12, "y = {}", values[1]);

    // The slave's own log line comes through the logger callback.
    let log = c.take_log();
    assert!(
        log.iter()
            .any(|r| r.message.contains("halfway: x = 0.382500 (python side)")),
        "{log:?}"
    );
    let err = c.set_real(&[u, x], &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                value_references: 2,
                values: 1,
                ..
            }
        ),
        "{err}"
    );
    c.terminate().unwrap();
}

// ---------------------------------------------------------------------------------------------
// (c) archives that try to escape or explode

#[test]
fn zip_slip_entry_is_refused_by_name_and_nothing_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let parent = tmp.path().join("unpack");
    std::fs::create_dir(&parent).unwrap();
    let archive = tmp.path().join("evil.fmu");
    let md = probe_model_description("2.0");
    write_zip(
        &archive,
        &[
            ("modelDescription.xml", md.as_bytes()),
            ("../evil.txt", b"pwned"),
        ],
    );
    let options = OpenOptions {
        unpack_parent: Some(parent.clone()),
        ..OpenOptions::default()
    };
    let err = Fmu::open_with(&archive, &options).unwrap_err();
    assert!(
        matches!(&err, ImportError::UnsafeEntry { entry, .. } if entry == "../evil.txt"),
        "{err}"
    );
    assert_says(&err, &["'../evil.txt'"]);
    assert!(!parent.join("evil.txt").exists() && !tmp.path().join("evil.txt").exists());
    // The private unpack directory is gone again and no entry was written at all.
    assert_eq!(std::fs::read_dir(&parent).unwrap().count(), 0);

    for (name, reason) in [
        ("/etc/evil.txt", "absolute paths are not allowed"),
        (
            "resources/../../evil.txt",
            "'..' components would escape the unpack directory",
        ),
    ] {
        write_zip(&archive, &[(name, b"x")]);
        let err = Fmu::open_with(&archive, &options).unwrap_err().to_string();
        assert!(
            err.contains(&format!("'{name}'")) && err.contains(reason),
            "{err}"
        );
    }
}

#[test]
fn symlink_entry_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = tmp.path().join("link.fmu");
    let file = std::fs::File::create(&archive).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default();
    zip.add_symlink("resources/passwd", "/etc/passwd", options)
        .unwrap();
    zip.finish().unwrap();
    let err = Fmu::open(&archive).unwrap_err().to_string();
    assert!(
        err.contains("'resources/passwd'") && err.contains("symbolic links are not allowed"),
        "{err}"
    );
}

#[test]
fn oversized_archive_is_refused_with_the_limit() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = tmp.path().join("big.fmu");
    let big = vec![0u8; 4096];
    write_zip(&archive, &[("a.bin", &big), ("b.bin", &big)]);
    let options = OpenOptions {
        max_unpacked_size: 6000,
        ..OpenOptions::default()
    };
    let err = Fmu::open_with(&archive, &options).unwrap_err();
    assert!(
        matches!(&err, ImportError::TooLarge { total: 8192, limit: 6000, entry: Some(e), .. } if e == "b.bin"),
        "{err}"
    );
    assert_says(&err, &["above the limit of 6000 bytes"]);
}

// ---------------------------------------------------------------------------------------------
// (d) a missing symbol

#[test]
fn missing_symbol_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &["PROBE_OMIT_SOME"]);
    let err = Fmu::open(&dir).unwrap_err();
    match &err {
        ImportError::MissingSymbol {
            symbol,
            all_missing,
            ..
        } => {
            // fmi2DoStep comes before fmi2GetBooleanStatus in fmi2Functions.h.
            assert_eq!(symbol, "fmi2DoStep");
            assert_eq!(all_missing, &["fmi2DoStep", "fmi2GetBooleanStatus"]);
        }
        other => panic!("expected MissingSymbol, got {other}"),
    }
    assert_says(&err, &["does not export fmi2DoStep"]);
}

// ---------------------------------------------------------------------------------------------
// (e), (f), (g): broken model descriptions and binaries

#[test]
fn malformed_xml_reports_its_position() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let good = probe_model_description("2.0");
    // Break the end tag of the 2nd ScalarVariable; find its line independently.
    let broken = good.replacen(
        "<Real start=\"0\"/></ScalarVariable>",
        "<Real start=\"0\"/></ScalarVariabel>",
        1,
    );
    assert_ne!(broken, good);
    let line = broken
        .lines()
        .position(|l| l.contains("</ScalarVariabel>"))
        .unwrap()
        + 1;
    std::fs::write(dir.join("modelDescription.xml"), &broken).unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    match &err {
        ImportError::Xml {
            line: l, column, ..
        } => {
            assert_eq!(*l, line, "{err}");
            assert!(*column > 1, "{err}");
        }
        other => panic!("expected an Xml error, got {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains(&format!("modelDescription.xml:{line}:")) && text.contains("ScalarVariabel"),
        "{text}"
    );

    // Not XML at all: a position too, not a panic.
    std::fs::write(dir.join("modelDescription.xml"), "garbage <<< >>>").unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    assert!(matches!(err, ImportError::Xml { line: 1, .. }), "{err}");
}

#[test]
fn fmi_version_3_is_refused_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    std::fs::write(
        dir.join("modelDescription.xml"),
        probe_model_description("3.0"),
    )
    .unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    assert!(
        matches!(&err, ImportError::UnsupportedFmiVersion { found, .. } if found == "3.0"),
        "{err}"
    );
    assert_says(&err, &["fmiVersion is \"3.0\"", "FMI 2.0 only"]);
}

#[test]
fn missing_linux64_binary_names_the_expected_path_and_the_platforms_present() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    std::fs::rename(dir.join("binaries/linux64"), dir.join("binaries/win64")).unwrap();
    std::fs::create_dir(dir.join("binaries/darwin64")).unwrap();
    let err = Fmu::open(&dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the FMU has no binary for this platform: expected binaries/linux64/Probe.so; \
         platforms present in binaries/: darwin64, win64"
    );
}

#[test]
fn model_exchange_only_fmu_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let md = probe_model_description("2.0")
        .replace("<CoSimulation", "<ModelExchange")
        .replace("</CoSimulation>", "</ModelExchange>");
    std::fs::write(dir.join("modelDescription.xml"), md).unwrap();
    let err = Fmu::open(&dir).unwrap_err().to_string();
    assert!(
        err.contains("no <CoSimulation> element (it is a Model Exchange FMU)"),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------------
// (h), (i) and the rest of the Instance API on the Probe FMU

#[test]
fn length_mismatch_makes_no_call() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let so = dir.join("binaries/linux64/Probe.so");
    let fmu = Fmu::open(&dir).unwrap();
    let mut c = fmu.instantiate("probe", false).unwrap();
    let (input, k) = (
        c.value_reference("in").unwrap(),
        c.value_reference("k").unwrap(),
    );
    c.set_real(&[input], &[1.0]).unwrap();
    assert_eq!(probe_counters(&so)[3], 1);
    let err = c.set_real(&[input, k], &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2SetReal",
                value_references: 2,
                values: 1
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "fmi2SetReal: 2 value references but 1 values were given (no call was made)"
    );
    assert_eq!(
        probe_counters(&so)[3],
        1,
        "the FMU must not have been called"
    );
    let mut out = [0.0; 3];
    let err = c.get_real(&[input], &mut out).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2GetReal",
                ..
            }
        ),
        "{err}"
    );
    let err = c.get_integer(&[3, 7], &mut [0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2GetInteger",
                ..
            }
        ),
        "{err}"
    );
    let err = c.set_boolean(&[6], &[]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2SetBoolean",
                ..
            }
        ),
        "{err}"
    );
    let err = c.get_string(&[4, 5], &mut [String::new()]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2GetString",
                ..
            }
        ),
        "{err}"
    );
    // The instance's own counter agrees: exactly one fmi2SetReal reached the FMU.
    let mut calls = [0];
    c.get_integer(&[3], &mut calls).unwrap();
    assert_eq!(calls, [1]);
}

#[test]
fn unknown_variable_name_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&make_probe_dir(&tmp.path().join("Probe"), &[])).unwrap();
    let c = fmu.instantiate("probe", false).unwrap();
    let err = c.value_reference("no_such_signal").unwrap_err();
    assert_eq!(
        err.to_string(),
        "model 'Probe' has no variable named 'no_such_signal'"
    );
}

#[test]
fn probe_steps_exactly_and_maps_every_status() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&make_probe_dir(&tmp.path().join("Probe"), &[])).unwrap();
    let md = fmu.model_description();
    assert_eq!(md.default_experiment.unwrap().step_size, Some(0.01));
    assert_eq!(md.model_variables.len(), 9);
    assert_eq!(md.model_structure.outputs[0].dependencies, Some(vec![2, 3]));
    let mut c = fmu.instantiate("probe", false).unwrap();
    let vr = |name: &str| fmu.value_reference(name).unwrap();
    let (x, input, k) = (vr("x"), vr("in"), vr("k"));
    start(&mut c);
    // x' = k·in with in piecewise constant: x(1 s) = Σ k·in_n·h exactly.
    let mut expected = 0.0;
    for n in 0..100 {
        let value = (n as f64 * 0.37).cos();
        c.set_real(&[input], &[value]).unwrap();
        c.do_step(n as f64 * 0.01, 0.01, true).unwrap();
        expected += value * 0.01;
    }
    let mut out = [0.0];
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], expected);

    // fmi2Warning is success, with a warning on the log crate naming the call.
    let _ = capture();
    c.set_real(&[k], &[-2.0]).unwrap();
    assert!(
        capture()
            .0
            .lock()
            .unwrap()
            .iter()
            .any(|(_, level, text)| *level == log::Level::Warn
                && text.contains("fmi2SetReal returned fmi2Warning")
                && text.contains("k = -2 is negative")),
        "no warning logged"
    );
    // fmi2Discard: an error that says so, carrying the FMU's message; the instance survives.
    let err = c.do_step(1.0, 5.0, true).unwrap_err();
    assert!(err.is_discard(), "{err}");
    assert_eq!(
        err.to_string(),
        "fmi2DoStep returned fmi2Discard for instance 'probe'; the FMU logged: \
         fmi2Discard: step size 5 too large, stopped at t = 1"
    );
    assert!((c.last_successful_time().unwrap() - 1.0).abs() < 1e-12);
    // fmi2Error with the FMU's own message.
    let err = c.do_step(1.0, -1.0, true).unwrap_err();
    assert_eq!(err.status(), Some(Status::Error));
    assert_eq!(err.messages().len(), 1);
    assert_eq!(
        err.messages()[0].message,
        "communication step size must be > 0, got -1"
    );
    assert_eq!(err.messages()[0].instance_name, "probe");
    let err = c.get_real(&[42], &mut out).unwrap_err();
    assert_says(&err, &["unknown value reference 42"]);
    // Reset brings the instance back (x = 0) after the error.
    c.reset().unwrap();
    start(&mut c);
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], 0.0);

    // Booleans, strings.
    c.set_boolean(&[vr("flag")], &[true]).unwrap();
    let mut flag = [false];
    c.get_boolean(&[vr("flag")], &mut flag).unwrap();
    assert_eq!(flag, [true], "fmi2Boolean 7 is true");
    c.set_string(&[vr("label")], &["a label with ünïcode"])
        .unwrap();
    let mut label = [String::new()];
    c.get_string(&[vr("label")], &mut label).unwrap();
    assert_eq!(label[0], "a label with ünïcode");
    let err = c.set_string(&[vr("label")], &["nul\0inside"]).unwrap_err();
    assert!(matches!(err, FmiError::NulInString { .. }), "{err}");

    // Serialized state round trip, and garbage refused by the FMU.
    c.set_real(&[input], &[1.5]).unwrap();
    c.do_step(0.0, 0.5, true).unwrap();
    let saved = c.serialize_fmu_state().unwrap();
    assert_eq!(saved.len(), 28);
    assert_eq!(&saved[..4], b"PRB1");
    c.do_step(0.5, 0.5, true).unwrap();
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], 1.5);
    c.deserialize_fmu_state(&saved).unwrap();
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], 0.75);
    let err = c.deserialize_fmu_state(&saved[..10]).unwrap_err();
    assert_says(&err, &["bad serialized state of 10 bytes"]);
}

#[test]
fn logger_shim_formats_long_messages_and_reaches_the_log_crate() {
    let capture = capture();
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&make_probe_dir(&tmp.path().join("Probe"), &[])).unwrap();
    let mut c = fmu.instantiate("long-logger", true).unwrap();
    let first = c.take_log();
    assert_eq!(first.len(), 1, "{first:?}");
    assert!(
        first[0]
            .message
            .starts_with("instantiated 'long-logger' with resources at file://")
    );
    assert!(c.take_log().is_empty(), "take_log drains");
    // The formatted text is 1023 characters for length 984 (fits the shim's 1024-byte stack
    // buffer with its NUL), 1024 for 985 (the heap path) and ~100 kB for 100 000.
    for length in [10, 984, 985, 100_000] {
        c.set_integer(&[fmu.value_reference("log_length").unwrap()], &[length])
            .unwrap();
        let expected_text: String = (0..length)
            .map(|j| (b'a' + (j % 26) as u8) as char)
            .collect();
        let expected = format!("long message: {expected_text} ({length} characters, 0.500)");
        let log = c.take_log();
        assert_eq!(log.len(), 1);
        assert_eq!(log[0].message.len(), expected.len(), "length {length}");
        assert_eq!(log[0].message, expected);
        assert_eq!(log[0].status, Status::Ok);
        assert_eq!(log[0].category, "logAll");
        assert_eq!(log[0].instance_name, "long-logger");
    }
    // Forwarded to the log crate: target "fmu", debug level.
    let records = capture.0.lock().unwrap();
    assert!(records.iter().any(|(target, level, text)| target == "fmu"
        && *level == log::Level::Debug
        && text.contains("[long-logger]")
        && text.contains("(985 characters, 0.500)")));
}

#[test]
fn resource_location_is_a_percent_encoded_file_uri_the_fmu_can_open() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let archive = tmp.path().join("Probe.fmu");
    zip_dir(&dir, &archive);
    let parent = tmp.path().join("dir with spaces & ümlauts");
    std::fs::create_dir(&parent).unwrap();
    let fmu = Fmu::open_with(
        &archive,
        &OpenOptions {
            unpack_parent: Some(parent.clone()),
            ..OpenOptions::default()
        },
    )
    .unwrap();
    assert!(fmu.directory().starts_with(parent.canonicalize().unwrap()));
    let mut c = fmu.instantiate("probe", false).unwrap();
    let mut strings = [String::new(), String::new()];
    c.get_string(&[5, 4], &mut strings).unwrap();
    let [location, text] = strings;
    assert!(
        location.starts_with("file:///") && location.ends_with("/resources"),
        "{location}"
    );
    assert!(
        location.contains("dir%20with%20spaces%20%26%20%C3%BCmlauts"),
        "{location}"
    );
    assert!(!location.contains(' '));
    assert_eq!(location, file_uri(&fmu.directory().join("resources")));
    // The FMU decoded the URI itself (RFC 3986) and read the file through it.
    assert_eq!(text, "hello from resources");
}

#[test]
fn instances_keep_the_library_and_directory_alive_and_drop_terminates_and_frees() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let archive = tmp.path().join("Probe.fmu");
    zip_dir(&dir, &archive);
    let fmu = Fmu::open(&archive).unwrap();
    let unpacked = fmu.directory().to_path_buf();
    let so = fmu.library_path().to_path_buf();
    let mut initialised = fmu.instantiate("a", false).unwrap();
    let fresh = fmu.instantiate("b", false).unwrap();
    start(&mut initialised);
    drop(fmu);
    // The Fmu handle is gone, the instances still work and the unpacked files are still there.
    let mut out = [0.0];
    initialised.set_real(&[1], &[2.0]).unwrap();
    initialised.do_step(0.0, 0.5, true).unwrap();
    initialised.get_real(&[0], &mut out).unwrap();
    assert_eq!(out[0], 1.0);
    assert!(so.is_file());
    assert_eq!(probe_counters(&so), [2, 0, 0, 1]);
    drop(fresh); // never initialised: freed without fmi2Terminate
    assert_eq!(probe_counters(&so), [2, 0, 1, 1]);
    // Moving an instance to another thread is allowed (Send); its drop there terminates it.
    std::thread::spawn(move || {
        let mut out = [0.0];
        initialised.get_real(&[0], &mut out).unwrap();
        assert_eq!(out[0], 1.0);
    })
    .join()
    .unwrap();
    // The last owner is gone: library unloaded, unpack directory deleted.
    assert!(
        !unpacked.exists(),
        "{} should have been removed",
        unpacked.display()
    );
}

#[test]
fn dropping_an_initialised_instance_calls_terminate_then_free() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let so = dir.join("binaries/linux64/Probe.so");
    let fmu = Fmu::open(&dir).unwrap();
    let mut c = fmu.instantiate("t", false).unwrap();
    start(&mut c);
    drop(c);
    assert_eq!(probe_counters(&so), [1, 1, 1, 0]);
    let mut c = fmu.instantiate("u", false).unwrap();
    start(&mut c);
    c.terminate().unwrap();
    drop(c); // already terminated: not terminated twice
    assert_eq!(probe_counters(&so), [2, 2, 2, 0]);
}

#[test]
fn wrong_guid_makes_instantiate_fail_with_the_fmu_message() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let md = probe_model_description("2.0").replace(PROBE_GUID, "{another-guid}");
    std::fs::write(dir.join("modelDescription.xml"), md).unwrap();
    let fmu = Fmu::open(&dir).unwrap();
    let err = fmu.instantiate("g", false).unwrap_err();
    assert_eq!(
        err.to_string(),
        "fmi2Instantiate returned NULL for instance 'g' of model 'Probe'; the FMU logged: \
         fmi2Error: wrong guid {another-guid}"
    );
}

#[test]
fn not_an_fmu_gives_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nothing.fmu");
    assert_eq!(
        Fmu::open(&missing).unwrap_err().to_string(),
        format!("{} does not exist", missing.display())
    );
    let text = tmp.path().join("text.fmu");
    std::fs::write(&text, "this is not a zip file").unwrap();
    let err = Fmu::open(&text).unwrap_err();
    assert!(matches!(err, ImportError::Zip { .. }), "{err}");
    assert_says(&err, &["is not a valid FMU archive (zip)"]);
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let err = Fmu::open(&empty).unwrap_err().to_string();
    assert!(
        err.ends_with("modelDescription.xml does not exist"),
        "{err}"
    );
}

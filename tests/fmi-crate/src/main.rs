//! Drives one FMI 2.0 Co-Simulation FMU through the `fmi` 0.8 crate: an importer written
//! independently of the project's own (bindgen bindings, its own unpacking, its own callbacks
//! with a NULL componentEnvironment). The interop test feeds it a script on stdin and compares
//! what it prints with the project's importer, sample by sample.
//!
//! Script, one command per line (`#` starts a comment):
//!
//! ```text
//! fmu PATH                  the .fmu to load (first)
//! real NAME VALUE           set a Real parameter before initialisation
//! integer NAME VALUE        set an Integer parameter before initialisation
//! step H SETPOINT MEASUREMENT
//!                           set the inputs, read `u`, then fmi2DoStep(t, H): prints u as the
//!                           16 hex digits of its IEEE-754 bits, so the comparison is exact;
//!                           t = n·H at the n-th step (one H per script)
//! cycle H IN=VALUE,… OUT,…  any model: set the Real inputs, read the Real outputs (printed
//!                           as above, space-separated), then fmi2DoStep(t, H)
//! ```
//!
//! Initialisation mode is entered and left before the first `step`. Exit status 1 with a
//! message on stderr for any error, naming the line.

use std::io::{BufRead, Write};
use std::process::ExitCode;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiImport;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmi-crate-runner: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The loaded FMU, its instance and the number of steps taken.
struct Session {
    import: Fmi2Import,
    instance: InstanceCS,
    initialised: bool,
    steps: u64,
}

fn run() -> Result<(), String> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut session: Option<Session> = None;
    for (n, line) in stdin.lock().lines().enumerate() {
        let line = line.map_err(|e| format!("reading stdin: {e}"))?;
        let words: Vec<&str> = line
            .split('#')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        if words.is_empty() {
            continue;
        }
        let at = |e: String| format!("line {}: {e}", n + 1);
        command(&words, &mut session, &mut out).map_err(at)?;
    }
    if let Some(s) = session.as_mut() {
        s.instance
            .terminate()
            .map_err(|e| format!("terminate: {e:?}"))?;
    }
    out.flush().map_err(|e| format!("writing stdout: {e}"))
}

fn number<T: std::str::FromStr>(word: Option<&&str>, what: &str) -> Result<T, String> {
    let w = word.ok_or_else(|| format!("missing {what}"))?;
    w.parse()
        .map_err(|_| format!("{what} {w:?} is not a number"))
}

fn command(
    words: &[&str],
    session: &mut Option<Session>,
    out: &mut impl Write,
) -> Result<(), String> {
    if words[0] == "fmu" {
        let path = words.get(1).ok_or("fmu: missing PATH")?;
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|e| format!("import {path}: {e:?}"))?;
        let md = import.model_description();
        if md.fmi_version != "2.0" {
            return Err(format!("fmiVersion is {:?}, not 2.0", md.fmi_version));
        }
        let mut instance = import
            .instantiate_cs("fmi-crate", false, true)
            .map_err(|e| format!("instantiate: {e:?}"))?;
        instance
            .setup_experiment(None, 0.0, None)
            .map_err(|e| format!("setup experiment: {e:?}"))?;
        *session = Some(Session {
            import,
            instance,
            initialised: false,
            steps: 0,
        });
        return Ok(());
    }
    let s = session
        .as_mut()
        .ok_or("the first command must be `fmu PATH`")?;
    let vr = |name: &str| -> Result<u32, String> {
        s.import
            .model_description()
            .get_model_variables()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("the FMU has no variable {name:?}"))
    };
    match words[0] {
        "real" | "integer" => {
            let name = words.get(1).ok_or("missing NAME")?;
            let r = vr(name)?;
            let inst = &mut s.instance;
            if words[0] == "real" {
                let v: f64 = number(words.get(2), "VALUE")?;
                inst.set_real(&[r], &[v])
            } else {
                let v: i32 = number(words.get(2), "VALUE")?;
                inst.set_integer(&[r], &[v])
            }
            .map_err(|e| format!("set {name}: {e:?}"))?;
        }
        "cycle" => {
            let h: f64 = number(words.get(1), "H")?;
            let mut inputs = (Vec::new(), Vec::new());
            for pair in words.get(2).ok_or("missing IN=VALUE,…")?.split(',') {
                let (name, value) = pair
                    .split_once('=')
                    .ok_or_else(|| format!("{pair:?} is not NAME=VALUE"))?;
                inputs.0.push(vr(name)?);
                inputs.1.push(number::<f64>(Some(&value), "VALUE")?);
            }
            let outputs = words
                .get(3)
                .ok_or("missing OUT,…")?
                .split(',')
                .map(vr)
                .collect::<Result<Vec<u32>, String>>()?;
            communication_step(s, h, &inputs.0, &inputs.1, &outputs, out)?;
        }
        "step" => {
            let h: f64 = number(words.get(1), "H")?;
            let setpoint: f64 = number(words.get(2), "SETPOINT")?;
            let measurement: f64 = number(words.get(3), "MEASUREMENT")?;
            let io = [vr("setpoint")?, vr("measurement")?];
            let u = vr("u")?;
            communication_step(s, h, &io, &[setpoint, measurement], &[u], out)?;
        }
        other => return Err(format!("unknown command {other:?}")),
    }
    Ok(())
}

/// One communication step of `step` and `cycle`: initialisation mode entered and left before
/// the first, the Real `inputs` set to `values`, the Real `outputs` read and printed as the
/// 16 hex digits of their bits (space-separated), then fmi2DoStep(t, h) at the n-th step.
fn communication_step(
    s: &mut Session,
    h: f64,
    inputs: &[u32],
    values: &[f64],
    outputs: &[u32],
    out: &mut impl Write,
) -> Result<(), String> {
    let inst = &mut s.instance;
    if !s.initialised {
        inst.enter_initialization_mode()
            .map_err(|e| format!("enter initialization mode: {e:?}"))?;
        inst.exit_initialization_mode()
            .map_err(|e| format!("exit initialization mode: {e:?}"))?;
        s.initialised = true;
    }
    inst.set_real(inputs, values)
        .map_err(|e| format!("set inputs: {e:?}"))?;
    let mut v = vec![0.0; outputs.len()];
    inst.get_real(outputs, &mut v)
        .map_err(|e| format!("get outputs: {e:?}"))?;
    let text: Vec<String> = v.iter().map(|x| format!("{:016x}", x.to_bits())).collect();
    writeln!(out, "{}", text.join(" ")).map_err(|e| format!("stdout: {e}"))?;
    // t_n = n·h, as the project's master computes it (never a running sum).
    let t = s.steps as f64 * h;
    inst.do_step(t, h, true)
        .map_err(|e| format!("do step at t = {t}: {e:?}"))?;
    s.steps += 1;
    Ok(())
}

//! A controller backend that drives an FMU instance through the importer (the real C ABI).
use std::sync::Arc;

use fopid_fmu::core::Parameters;

use super::backend::{BackendError, ControllerBackend};
use fopid_fmu::variables::Value;
use fopid_importer::{FmiError, Fmu, Instance};
use fopid_robot::gains::fmu_parameters;

/// One instance of a FOPID controller FMU (`FopidController.fmu` or any FMU with the same
/// variable names: inputs `setpoint`, `measurement`, output `u`, the parameters of
/// [`fopid_robot::gains`]).
#[derive(Debug)]
pub struct FmuController {
    instance: Instance,
    name: String,
    inputs: [u32; 2],
    output: [u32; 1],
    terminated: bool,
}

fn error(instance: &str, call: &'static str, e: FmiError) -> BackendError {
    BackendError {
        instance: instance.to_string(),
        call,
        message: e.to_string(),
    }
}

impl FmuController {
    /// Instantiate `name`, set every parameter of `params` (so the run does not depend on
    /// the FMU's start values), set up the experiment from `start_time` to `stop_time`
    /// (`None`: no stop time; the FMU designs its fast GL kernel for that horizon) and
    /// initialise. `logging_on` is passed to fmi2Instantiate.
    pub fn new(
        fmu: &Arc<Fmu>,
        name: &str,
        params: &Parameters,
        start_time: f64,
        stop_time: Option<f64>,
        logging_on: bool,
    ) -> Result<Self, BackendError> {
        let mut instance = fmu
            .instantiate(name, logging_on)
            .map_err(|e| error(name, "fmi2Instantiate", e))?;
        let vr = |var: &str| {
            fmu.value_reference(var)
                .map_err(|e| error(name, "value_reference", e))
        };
        let inputs = [vr("setpoint")?, vr("measurement")?];
        let output = [vr("u")?];
        let (mut real_vr, mut real_val) = (Vec::new(), Vec::new());
        let (mut int_vr, mut int_val) = (Vec::new(), Vec::new());
        let (mut bool_vr, mut bool_val) = (Vec::new(), Vec::new());
        for (var, value) in fmu_parameters(params) {
            let r = vr(var.name)?;
            match value {
                Value::Real(x) => (real_vr.push(r), real_val.push(x)),
                Value::Integer(n) => (int_vr.push(r), int_val.push(n)),
                Value::Boolean(b) => (bool_vr.push(r), bool_val.push(b)),
            };
        }
        instance
            .setup_experiment(None, start_time, stop_time)
            .map_err(|e| error(name, "fmi2SetupExperiment", e))?;
        instance
            .set_real(&real_vr, &real_val)
            .map_err(|e| error(name, "fmi2SetReal (parameters)", e))?;
        instance
            .set_integer(&int_vr, &int_val)
            .map_err(|e| error(name, "fmi2SetInteger (parameters)", e))?;
        instance
            .set_boolean(&bool_vr, &bool_val)
            .map_err(|e| error(name, "fmi2SetBoolean (parameters)", e))?;
        instance
            .enter_initialization_mode()
            .map_err(|e| error(name, "fmi2EnterInitializationMode", e))?;
        instance
            .exit_initialization_mode()
            .map_err(|e| error(name, "fmi2ExitInitializationMode", e))?;
        Ok(FmuController {
            instance,
            name: name.to_string(),
            inputs,
            output,
            terminated: false,
        })
    }

    /// The importer's instance.
    pub fn instance(&self) -> &Instance {
        &self.instance
    }
}

impl ControllerBackend for FmuController {
    fn name(&self) -> &str {
        &self.name
    }

    fn evaluate(&mut self, setpoint: f64, measurement: f64) -> Result<f64, BackendError> {
        self.instance
            .set_real(&self.inputs, &[setpoint, measurement])
            .map_err(|e| error(&self.name, "fmi2SetReal", e))?;
        let mut u = [0.0];
        self.instance
            .get_real(&self.output, &mut u)
            .map_err(|e| error(&self.name, "fmi2GetReal", e))?;
        Ok(u[0])
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), BackendError> {
        self.instance
            .do_step(t, h, true)
            .map_err(|e| error(&self.name, "fmi2DoStep", e))
    }

    fn terminate(&mut self) -> Result<(), BackendError> {
        if !self.terminated {
            self.instance
                .terminate()
                .map_err(|e| error(&self.name, "fmi2Terminate", e))?;
            self.terminated = true;
        }
        Ok(())
    }
}

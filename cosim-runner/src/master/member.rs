//! One FMU of a run: its instance, its file (for messages) and the FMU states saved for step
//! rejection, with the calls the master makes on it.

use std::path::{Path, PathBuf};

use crate::import::{FmiError, Fmu, FmuState, Instance, InstanceOptions, LogEcho, StepResult};

use super::error::MasterError;
use super::wiring::Setting;

/// One FMU instance of a run.
pub(crate) struct Member {
    pub(crate) instance: Instance,
    /// The archive it came from, named in every error.
    pub(crate) file: PathBuf,
    /// The state before the current (sub)step, for Discard retries.
    pub(crate) saved: Option<FmuState>,
    /// The state at the start of the current grid step, for retries after a failed check.
    pub(crate) checkpoint: Option<FmuState>,
}

/// Which saved FMU state an operation uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Slot {
    Step,
    Checkpoint,
}

impl Member {
    /// Turns an FMI error of this FMU into the master's error naming its file.
    pub(crate) fn fail(&self) -> impl Fn(FmiError) -> MasterError + '_ {
        move |source| MasterError::Fmi {
            fmu: self.file.clone(),
            source,
        }
    }

    pub(crate) fn apply(&mut self, settings: &[Setting]) -> Result<(), MasterError> {
        for setting in settings {
            let result = match *setting {
                Setting::Real(vr, x) => self.instance.set_real(&[vr], &[x]),
                Setting::Integer(vr, i) => self.instance.set_integer(&[vr], &[i]),
                Setting::Boolean(vr, b) => self.instance.set_boolean(&[vr], &[b]),
            };
            result.map_err(self.fail())?;
        }
        Ok(())
    }

    /// The master's error of an FMI error of this FMU on the path of every step, boxed so
    /// that the passing path returns one register.
    #[cold]
    #[inline(never)]
    fn failed(&self, source: FmiError) -> Box<MasterError> {
        Box::new(self.fail()(source))
    }

    /// `fmi2GetReal` of `vrs` into `values`.
    #[inline]
    pub(crate) fn get(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Box<MasterError>> {
        match self.instance.get_real(vrs, values) {
            Ok(()) => Ok(()),
            Err(source) => Err(self.failed(source)),
        }
    }

    /// `fmi2SetReal` of `values` into `vrs`.
    #[inline]
    pub(crate) fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Box<MasterError>> {
        match self.instance.set_real(vrs, values) {
            Ok(()) => Ok(()),
            Err(source) => Err(self.failed(source)),
        }
    }

    pub(crate) fn slot(&mut self, slot: Slot) -> (&mut Instance, &mut Option<FmuState>) {
        match slot {
            Slot::Step => (&mut self.instance, &mut self.saved),
            Slot::Checkpoint => (&mut self.instance, &mut self.checkpoint),
        }
    }

    pub(crate) fn save(&mut self, slot: Slot) -> Result<(), MasterError> {
        let (instance, saved) = self.slot(slot);
        let result = match saved.as_mut() {
            Some(state) => instance.update_fmu_state(state),
            None => instance.get_fmu_state().map(|s| *saved = Some(s)),
        };
        result.map_err(self.fail())
    }

    pub(crate) fn restore(&mut self, slot: Slot) -> Result<(), MasterError> {
        let (instance, saved) = self.slot(slot);
        let result = match saved.as_ref() {
            Some(state) => instance.set_fmu_state(state),
            None => Ok(()),
        };
        result.map_err(self.fail())
    }

    /// `fmi2DoStep`; a Discard becomes [`MasterError::Discarded`] with the FMU's last message.
    #[inline(always)]
    pub(crate) fn step(&mut self, tc: f64, h: f64) -> Result<(), Box<MasterError>> {
        match self.instance.do_step(tc, h, false) {
            Ok(StepResult::Ok | StepResult::Warning) => Ok(()),
            Ok(StepResult::Discard {
                terminated,
                last_successful_time,
            }) => Err(self.discarded(tc, h, terminated, last_successful_time)),
            Err(source) => Err(self.failed(source)),
        }
    }

    /// The error of a step from `tc` by `h` the FMU discarded.
    #[cold]
    #[inline(never)]
    fn discarded(
        &self,
        tc: f64,
        h: f64,
        terminated: bool,
        last_successful_time: f64,
    ) -> Box<MasterError> {
        Box::new(MasterError::Discarded {
            fmu: self.file.clone(),
            instance: self.instance.name().to_string(),
            time: tc,
            step: h,
            last_successful_time,
            terminated,
            message: self
                .instance
                .log_lines()
                .last()
                .map(|l| l.message.replace('\n', " ")),
        })
    }
}

pub(crate) fn open(file: &Path) -> Result<Fmu, MasterError> {
    Ok(Fmu::open(file)?)
}

pub(crate) fn instantiate(fmu: &Fmu, file: &Path, name: &str) -> Result<Member, MasterError> {
    let options = InstanceOptions {
        logging_on: true,
        echo: LogEcho::Off,
        ..InstanceOptions::default()
    };
    let instance = fmu
        .instantiate(name, &options)
        .map_err(|source| MasterError::Fmi {
            fmu: file.to_path_buf(),
            source,
        })?;
    Ok(Member {
        instance,
        file: file.to_path_buf(),
        saved: None,
        checkpoint: None,
    })
}

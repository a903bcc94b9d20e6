//! Runs that compare output bits: exact step ends, independent instances (alone,
//! interleaved, on threads), save/restore and serialization, and reset.

use std::ptr;

use fmi2_export::exports::*;
use fmi2_export::sys::fmi2Status::fmi2Error;
use fmi2_export::sys::*;
use fmi2_export::{Causality, VariableType};

use crate::harness::{variable, TestInstance};
use crate::suite::Conformance;

/// Output bits after each step of a run.
type Trace = Vec<Vec<u64>>;

impl Conformance<'_> {
    /// Steps `from..from + n` (time of step k is `t0 + k h`), the scenario setting the inputs
    /// before each; the output bits after each step. Non-finite outputs are a problem.
    pub(crate) fn run_steps(
        &self,
        instance: &TestInstance,
        from: u32,
        n: u32,
    ) -> Result<Trace, String> {
        let (reals, integers) = self.outputs();
        let h = self.step_size;
        let mut trace = Vec::with_capacity(n as usize);
        for k in from..from + n {
            let tc = self.start() + f64::from(k) * h;
            (self.input_schedule)(instance, tc)?;
            instance.expect_ok(
                instance.do_step(tc, h),
                &format!("fmi2DoStep(tc = {tc:?}, h = {h:?}) (step {k})"),
            )?;
            let values = instance.get_reals(&reals)?;
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(format!(
                    "output vr {} = {:?} after step {k}",
                    reals[i], values[i]
                ));
            }
            let mut bits: Vec<u64> = values.into_iter().map(f64::to_bits).collect();
            for &vr in &integers {
                let (status, value) = instance.get_integer_vr(vr);
                instance.expect_ok(status, &format!("fmi2GetInteger(vr {vr})"))?;
                bits.push(u64::from(value as u32));
            }
            trace.push(bits);
        }
        Ok(trace)
    }

    /// A new instance with `parameter` set (if any), initialized at the start time.
    pub(crate) fn configured(
        &self,
        name: &str,
        parameter: Option<(&str, f64)>,
    ) -> Result<TestInstance, String> {
        let instance = self.instance(name)?;
        if let Some((name, value)) = parameter {
            instance.set_real(name, value)?;
        }
        instance.initialize(self.start())?;
        Ok(instance)
    }

    /// An instance alone: configured, then run for all steps.
    pub(crate) fn alone(
        &self,
        name: &str,
        parameter: Option<(&str, f64)>,
    ) -> Result<Trace, String> {
        let instance = self.configured(name, parameter)?;
        self.run_steps(&instance, 0, self.steps)
    }

    /// Steps of 1/60 s (no multiple of any internal step) are accepted at `t0 + k h` and end
    /// exactly there.
    pub(crate) fn step_ends(&self) -> Result<(), String> {
        let instance = self.configured("step-ends", None)?;
        let h = 1.0 / 60.0;
        let t0 = self.start();
        for k in 0..6u32 {
            let tc = t0 + f64::from(k) * h;
            (self.input_schedule)(&instance, tc)?;
            instance.expect_ok(
                instance.do_step(tc, h),
                &format!("fmi2DoStep(tc = {tc:?}, h = 1/60)"),
            )?;
        }
        let mut last = f64::NAN;
        // SAFETY: a writable value.
        let status =
            unsafe { fmi2GetRealStatus(instance.component(), fmi2LastSuccessfulTime, &mut last) };
        instance.expect_ok(status, "fmi2GetRealStatus(fmi2LastSuccessfulTime)")?;
        let expected = t0 + 6.0 * h;
        if (last - expected).abs() > 1e-12 * expected.abs().max(1.0) {
            return Err(format!(
                "fmi2LastSuccessfulTime = {last:?} after six steps of 1/60 from {t0:?}, expected {expected:?}"
            ));
        }
        Ok(())
    }

    /// The parameter varied between the two independent instances, with its value there.
    fn variation(&self) -> Result<(&str, f64), String> {
        let chosen = match self.varied_parameter {
            Some(name) => variable(self.definition, name)?,
            None => self
                .definition
                .variables
                .iter()
                .find(|v| {
                    v.causality == Causality::Parameter
                        && matches!(v.kind, VariableType::Real { start: Some(s), .. } if s != 0.0)
                })
                .ok_or("no Real parameter with a nonzero start value to vary")?,
        };
        match chosen.kind {
            VariableType::Real { start: Some(s), .. } => Ok((chosen.name, s * 1.1)),
            _ => Err(format!(
                "{} is no Real parameter with a start value",
                chosen.name
            )),
        }
    }

    /// Two instances, one with the varied parameter: each alone, interleaved step by step, and
    /// each on its own thread give the same bits.
    pub(crate) fn independent_instances(&self) -> Result<(), String> {
        let varied = Some(self.variation()?);
        let alone_a = self.alone("a", None)?;
        let alone_b = self.alone("b", varied)?;
        if alone_a == alone_b {
            return Err(format!(
                "{varied:?} changes no output over {} steps: choose another varied_parameter",
                self.steps
            ));
        }
        let (a, b) = (self.configured("a", None)?, self.configured("b", varied)?);
        let (mut mixed_a, mut mixed_b) = (Vec::new(), Vec::new());
        for k in 0..self.steps {
            mixed_a.extend(self.run_steps(&a, k, 1)?);
            mixed_b.extend(self.run_steps(&b, k, 1)?);
        }
        if mixed_a != alone_a || mixed_b != alone_b {
            return Err("interleaved instances differ from each run alone".into());
        }
        let (thread_a, thread_b) = std::thread::scope(|scope| {
            let a = scope.spawn(|| self.alone("thread a", None));
            let b = scope.spawn(|| self.alone("thread b", varied));
            (a.join(), b.join())
        });
        let thread_a = thread_a.map_err(|_| "thread a panicked".to_string())??;
        let thread_b = thread_b.map_err(|_| "thread b panicked".to_string())??;
        if thread_a != alone_a || thread_b != alone_b {
            return Err("instances on two threads differ from each run alone".into());
        }
        Ok(())
    }

    /// Save at t1, run to t2, restore, rerun: bit-identical; the same through serialization
    /// into a fresh instance; a wrong size or truncated bytes are refused.
    pub(crate) fn save_and_restore(&self) -> Result<(), String> {
        let instance = self.configured("save", None)?;
        let t1 = self.steps / 2;
        let rest = self.steps - t1;
        self.run_steps(&instance, 0, t1)?;
        let state = instance.get_state()?;
        let first = self.run_steps(&instance, t1, rest)?;
        instance.expect_ok(instance.set_state(&state), "fmi2SetFMUstate")?;
        if self.run_steps(&instance, t1, rest)? != first {
            return Err(format!(
                "the rerun after fmi2SetFMUstate at step {t1} differs"
            ));
        }
        let bytes = instance.serialize(&state)?;
        let status = instance.serialize_with_size(&state, bytes.len() + 1);
        Self::refused(
            &instance,
            status,
            "fmi2SerializeFMUstate(size + 1)",
            &["fmi2SerializeFMUstate", "size"],
        )?;
        let fresh = self.instance("deserialized")?;
        let status = {
            let mut raw: fmi2FMUstate = ptr::null_mut();
            // SAFETY: `bytes` holds more than `bytes.len() - 1` bytes; the slot holds NULL.
            unsafe {
                fmi2DeSerializeFMUstate(
                    fresh.component(),
                    bytes.as_ptr().cast(),
                    bytes.len() - 1,
                    &mut raw,
                )
            }
        };
        Self::refused(
            &fresh,
            status,
            "fmi2DeSerializeFMUstate(truncated)",
            &["fmi2DeSerializeFMUstate"],
        )?;
        let restored = fresh.deserialize(&bytes)?;
        fresh.expect_ok(fresh.set_state(&restored), "fmi2SetFMUstate(deserialized)")?;
        if self.run_steps(&fresh, t1, rest)? != first {
            return Err(format!(
                "the run of a fresh instance from the deserialized state of step {t1} differs"
            ));
        }
        Ok(())
    }

    /// Run, terminate, reset, initialize again, rerun: identical; and equal to a fresh instance.
    pub(crate) fn reset_and_rerun(&self) -> Result<(), String> {
        let instance = self.configured("reset", None)?;
        let first = self.run_steps(&instance, 0, self.steps)?;
        instance.expect_ok(instance.terminate(), "fmi2Terminate")?;
        instance.expect_ok(instance.reset(), "fmi2Reset")?;
        let (status, _) = instance.get_real_vr(self.outputs().0.first().copied().unwrap_or(0));
        if status != fmi2Error {
            return Err(format!("fmi2GetReal right after fmi2Reset returned {status:?}: not back in the instantiated state"));
        }
        instance.take_lines();
        instance.initialize(self.start())?;
        if self.run_steps(&instance, 0, self.steps)? != first {
            return Err("the rerun after fmi2Reset differs".into());
        }
        if self.alone("fresh", None)? != first {
            return Err("a fresh instance's run differs from the first run".into());
        }
        Ok(())
    }
}

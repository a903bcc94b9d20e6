//! What the verifier reads from each FMU, by name: the plant's true state and the
//! controller's claims at every communication point, the plant's constants once after
//! initialization, and the controller's law and gains once before the run. Each is a struct of
//! named fields, generic over what a field holds: the FMU variable's name, its value
//! reference, or its position in the values one Get returns. No code indexes by position.

use crate::verify::Observation;

/// The plant outputs read at every communication point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantSignals<T> {
    /// `theta`: the hub angle (rad).
    pub theta: T,
    /// `theta_dot`: the hub rate (rad/s).
    pub theta_dot: T,
    /// `q[1]` to `q[4]`: the modal coordinates of the tip-normalised modes (m).
    pub q: [T; 4],
    /// `q_dot[1]` to `q_dot[4]`: their rates (m/s).
    pub q_dot: [T; 4],
    /// `w_tip = phi(L)^T q`: the tip deflection (m).
    pub w_tip: T,
    /// `m_eff`: the effective inertia the hub torque sees (kg m^2).
    pub m_eff: T,
    /// `M_theta_theta`: the mass matrix's hub entry (kg m^2).
    pub m_theta_theta: T,
    /// `M_theta_q1`: the mass matrix's coupling of the hub and mode 1 (kg m).
    pub m_theta_q1: T,
    /// `M_q1q1`: the mass matrix's entry of mode 1 (kg).
    pub m_q1q1: T,
    /// `elastic_energy = 1/2 q^T K q + 1/2 q_dot^T Mee q_dot` (J).
    pub elastic_energy: T,
}

/// The plant's FMU variable names.
pub const PLANT_SIGNALS: PlantSignals<&str> = PlantSignals {
    theta: "theta",
    theta_dot: "theta_dot",
    q: ["q[1]", "q[2]", "q[3]", "q[4]"],
    q_dot: ["q_dot[1]", "q_dot[2]", "q_dot[3]", "q_dot[4]"],
    w_tip: "w_tip",
    m_eff: "m_eff",
    m_theta_theta: "M_theta_theta",
    m_theta_q1: "M_theta_q1",
    m_q1q1: "M_q1q1",
    elastic_energy: "elastic_energy",
};

impl<T: Copy> PlantSignals<T> {
    /// The same fields through `f`, in declaration order (the first error stops).
    pub fn try_map<U, E>(
        &self,
        mut f: impl FnMut(T) -> Result<U, E>,
    ) -> Result<PlantSignals<U>, E> {
        Ok(PlantSignals {
            theta: f(self.theta)?,
            theta_dot: f(self.theta_dot)?,
            q: [f(self.q[0])?, f(self.q[1])?, f(self.q[2])?, f(self.q[3])?],
            q_dot: [
                f(self.q_dot[0])?,
                f(self.q_dot[1])?,
                f(self.q_dot[2])?,
                f(self.q_dot[3])?,
            ],
            w_tip: f(self.w_tip)?,
            m_eff: f(self.m_eff)?,
            m_theta_theta: f(self.m_theta_theta)?,
            m_theta_q1: f(self.m_theta_q1)?,
            m_q1q1: f(self.m_q1q1)?,
            elastic_energy: f(self.elastic_energy)?,
        })
    }
}

/// The controller outputs read at every communication point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerSignals<T> {
    /// `theta_d`: the reference angle at the last sample (rad).
    pub theta_d: T,
    /// `theta_d_dot`: the reference rate at the last sample (rad/s).
    pub theta_d_dot: T,
    /// `u`: the hub torque held over the next step (N m).
    pub u: T,
    /// `p`: the exponent of the sliding variable (the filtered scheduled value), in (0.5, 1].
    pub p: T,
    /// `r`: the exponent of the reaching law, in (0, 1].
    pub r: T,
    /// `m_hat`: the nominal effective inertia of the reduced dynamics (kg m^2).
    pub m_hat: T,
    /// `s = e_dot + lambda S_p(e)` (+ the tip-rate term for the tip-rate law): the sliding
    /// variable the controller claims (rad/s).
    pub s: T,
    /// `V`: the Lyapunov function the controller claims, `s^2 / 2` for the collocated law.
    pub v: T,
    /// `s2`: the paper law's sliding variable of the flexible channel (m/s; 0 otherwise).
    pub s2: T,
    /// `tau2_unapplied`: the torque the paper law asks of the flexible coordinate, not
    /// applied (N).
    pub tau2_unapplied: T,
    /// `band`: the band of `|s|` outside which `V` is claimed to decrease at every sample
    /// (rad/s).
    pub band: T,
}

/// The controller's FMU variable names.
pub const CONTROLLER_SIGNALS: ControllerSignals<&str> = ControllerSignals {
    theta_d: "theta_d",
    theta_d_dot: "theta_d_dot",
    u: "u",
    p: "p",
    r: "r",
    m_hat: "m_hat",
    s: "s",
    v: "V",
    s2: "s2",
    tau2_unapplied: "tau2_unapplied",
    band: "band",
};

impl<T: Copy> ControllerSignals<T> {
    /// The same fields through `f`, in declaration order (the first error stops).
    pub fn try_map<U, E>(
        &self,
        mut f: impl FnMut(T) -> Result<U, E>,
    ) -> Result<ControllerSignals<U>, E> {
        Ok(ControllerSignals {
            theta_d: f(self.theta_d)?,
            theta_d_dot: f(self.theta_d_dot)?,
            u: f(self.u)?,
            p: f(self.p)?,
            r: f(self.r)?,
            m_hat: f(self.m_hat)?,
            s: f(self.s)?,
            v: f(self.v)?,
            s2: f(self.s2)?,
            tau2_unapplied: f(self.tau2_unapplied)?,
            band: f(self.band)?,
        })
    }
}

/// Plant outputs that are constant after initialization, read once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantConstants<T> {
    /// Lowest natural frequency \[rad/s\]: sets the windows of `vibration_decay`.
    pub omega_1: T,
    /// Tip coupling `G` \[m/rad\]: the tip-rate law's true input gain.
    pub tip_coupling: T,
}

/// The plant's FMU variable names of its constants.
pub const PLANT_CONSTANTS: PlantConstants<&str> = PlantConstants {
    omega_1: "omega_1",
    tip_coupling: "tip_coupling",
};

/// Controller parameters the verifier recomputes `s` and its bounds with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerGains<I, R> {
    /// Integer `law`: 0 collocated, 1 paper, 2 tip-rate.
    pub law: I,
    /// Integer `nominal.n_modes`: the modes the tip-rate law's tip rate sums.
    pub nominal_modes: I,
    /// `lambda`: the sliding-surface gain.
    pub lambda: R,
    /// `k`: the reaching-law gain.
    pub k: R,
    /// `eps_e`: the regularisation band of `S_p(e)` (rad).
    pub eps_e: R,
    /// `eps_s`: the regularisation band of `S_r(s)` (rad/s); `|s| <= eps_s` counts as reached.
    pub eps_s: R,
    /// `lambda2`: the paper law's sliding-surface gain of the flexible channel.
    pub lambda2: R,
    /// `k2`: the paper law's reaching gain of the flexible channel.
    pub k2: R,
    /// `phi_b`: the boundary-layer width of the robust term (rad/s).
    pub phi_b: R,
    /// `gamma`: the tip-rate law's gain of the tip-rate term (rad/m).
    pub gamma: R,
}

/// The controller's FMU variable names of those parameters.
pub const CONTROLLER_GAINS: ControllerGains<&str, &str> = ControllerGains {
    law: "law",
    nominal_modes: "nominal.n_modes",
    lambda: "lambda",
    k: "k",
    eps_e: "eps_e",
    eps_s: "eps_s",
    lambda2: "lambda2",
    k2: "k2",
    phi_b: "phi_b",
    gamma: "gamma",
};

/// The positions of the plant signals when they are the first values read, in declaration
/// order (as the exchange lays them out unless two signals share a variable).
const PLANT_FIRST: PlantSignals<usize> = PlantSignals {
    theta: 0,
    theta_dot: 1,
    q: [2, 3, 4, 5],
    q_dot: [6, 7, 8, 9],
    w_tip: 10,
    m_eff: 11,
    m_theta_theta: 12,
    m_theta_q1: 13,
    m_q1q1: 14,
    elastic_energy: 15,
};

/// The same for the controller signals.
const CONTROLLER_FIRST: ControllerSignals<usize> = ControllerSignals {
    theta_d: 0,
    theta_d_dot: 1,
    u: 2,
    p: 3,
    r: 4,
    m_hat: 5,
    s: 6,
    v: 7,
    s2: 8,
    tau2_unapplied: 9,
    band: 10,
};

/// How many plant values the master reads at every communication point when it reads only the
/// observed signals, each once: the sixteen of [`PlantSignals`].
pub const PLANT_VALUES: usize = 16;

/// The same for the controller: the eleven of [`ControllerSignals`].
pub const CONTROLLER_VALUES: usize = 11;

/// Where the plant's block starts in an [`Observation`] \[bytes\]: after `t`.
const PLANT_BLOCK_AT: usize = std::mem::offset_of!(Observation, theta);

/// Where the controller's block starts in an [`Observation`] \[bytes\]: after the plant's.
const CONTROLLER_BLOCK_AT: usize = std::mem::offset_of!(Observation, theta_d);

/// The layout [`signal_blocks`] relies on: every observed signal of an
/// [`Observation`] (`repr(C)`, all `f64`) at the place of its position in [`PLANT_FIRST`] or
/// [`CONTROLLER_FIRST`] within its block, the blocks inside the struct. A reordered field stops
/// the build.
const _: () = {
    use std::mem::offset_of;
    let (p, c) = (&PLANT_FIRST, &CONTROLLER_FIRST);
    assert!(offset_of!(Observation, theta) == at(PLANT_BLOCK_AT, p.theta));
    assert!(offset_of!(Observation, theta_dot) == at(PLANT_BLOCK_AT, p.theta_dot));
    assert!(offset_of!(Observation, q) == at(PLANT_BLOCK_AT, p.q[0]));
    assert!(p.q[1] == p.q[0] + 1 && p.q[2] == p.q[0] + 2 && p.q[3] == p.q[0] + 3);
    assert!(offset_of!(Observation, q_dot) == at(PLANT_BLOCK_AT, p.q_dot[0]));
    assert!(p.q_dot[1] == p.q_dot[0] + 1 && p.q_dot[2] == p.q_dot[0] + 2);
    assert!(p.q_dot[3] == p.q_dot[0] + 3);
    assert!(offset_of!(Observation, w_tip) == at(PLANT_BLOCK_AT, p.w_tip));
    assert!(offset_of!(Observation, m_eff) == at(PLANT_BLOCK_AT, p.m_eff));
    assert!(offset_of!(Observation, m_theta_theta) == at(PLANT_BLOCK_AT, p.m_theta_theta));
    assert!(offset_of!(Observation, m_theta_q1) == at(PLANT_BLOCK_AT, p.m_theta_q1));
    assert!(offset_of!(Observation, m_q1q1) == at(PLANT_BLOCK_AT, p.m_q1q1));
    assert!(offset_of!(Observation, elastic_energy) == at(PLANT_BLOCK_AT, p.elastic_energy));
    assert!(CONTROLLER_BLOCK_AT == at(PLANT_BLOCK_AT, PLANT_VALUES));
    assert!(offset_of!(Observation, theta_d) == at(CONTROLLER_BLOCK_AT, c.theta_d));
    assert!(offset_of!(Observation, theta_d_dot) == at(CONTROLLER_BLOCK_AT, c.theta_d_dot));
    assert!(offset_of!(Observation, u) == at(CONTROLLER_BLOCK_AT, c.u));
    assert!(offset_of!(Observation, p) == at(CONTROLLER_BLOCK_AT, c.p));
    assert!(offset_of!(Observation, r) == at(CONTROLLER_BLOCK_AT, c.r));
    assert!(offset_of!(Observation, m_hat) == at(CONTROLLER_BLOCK_AT, c.m_hat));
    assert!(offset_of!(Observation, s_reported) == at(CONTROLLER_BLOCK_AT, c.s));
    assert!(offset_of!(Observation, v_reported) == at(CONTROLLER_BLOCK_AT, c.v));
    assert!(offset_of!(Observation, s2_reported) == at(CONTROLLER_BLOCK_AT, c.s2));
    assert!(offset_of!(Observation, tau2_unapplied) == at(CONTROLLER_BLOCK_AT, c.tau2_unapplied));
    assert!(offset_of!(Observation, band) == at(CONTROLLER_BLOCK_AT, c.band));
    assert!(at(CONTROLLER_BLOCK_AT, CONTROLLER_VALUES) <= size_of::<Observation>());
    assert!(align_of::<Observation>() == align_of::<f64>());
};

/// The offset of the `i`-th `f64` of a block that starts at `block` \[bytes\].
const fn at(block: usize, i: usize) -> usize {
    block + i * size_of::<f64>()
}

/// The sixteen plant signals of `observed` in the order of the fields of [`PlantSignals`], then
/// its eleven controller signals in that of [`ControllerSignals`], as one array the Gets can
/// write into.
#[inline(always)]
pub fn signal_blocks(observed: &mut Observation) -> &mut [f64; PLANT_VALUES + CONTROLLER_VALUES] {
    let base: *mut Observation = observed;
    // SAFETY: `Observation` is `repr(C)` and made of `f64` values only, and the assertions
    // above place its plant and then its controller signals at the 27 consecutive `f64` from
    // `PLANT_BLOCK_AT`, inside the struct: the array is in bounds, aligned and initialised, and
    // it borrows `observed` (the pointer is derived from the whole struct) mutably for as long
    // as it lives.
    unsafe { &mut *base.cast::<u8>().add(PLANT_BLOCK_AT).cast() }
}

/// Where each observed signal is in the values one Get of each FMU returns, and whether
/// those are the constant positions of the signals read first in declaration order (decided
/// once, when the reads are laid out).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SignalPositions {
    /// The plant's signals' positions in the values its Get returns.
    pub plant: PlantSignals<usize>,
    /// The controller's signals' positions in the values its Get returns.
    pub controller: ControllerSignals<usize>,
    first: bool,
}

impl SignalPositions {
    /// The positions, and whether they are those of the signals read first in declaration
    /// order.
    pub fn new(plant: PlantSignals<usize>, controller: ControllerSignals<usize>) -> Self {
        Self {
            plant,
            controller,
            first: plant == PLANT_FIRST && controller == CONTROLLER_FIRST,
        }
    }

    /// Whether the Gets of `plant_values` and `controller_values` values can write into an
    /// [`Observation`]'s blocks ([`signal_blocks`]): the signals are the first values in
    /// declaration order, and nothing else is read.
    pub fn read_in_place(&self, plant_values: usize, controller_values: usize) -> bool {
        self.first && plant_values == PLANT_VALUES && controller_values == CONTROLLER_VALUES
    }

    /// The observation at time `t` from the values one Get of each FMU returned. When the
    /// signals are the first values in declaration order, the positions are constants and the
    /// values are taken without a bounds check each.
    #[inline]
    pub fn observation(
        &self,
        t: f64,
        plant_values: &[f64],
        controller_values: &[f64],
        constants: &PlantConstants<f64>,
    ) -> Observation {
        if self.first {
            if let (Some(plant_values), Some(controller_values)) = (
                plant_values.first_chunk::<PLANT_VALUES>(),
                controller_values.first_chunk::<CONTROLLER_VALUES>(),
            ) {
                return gather(
                    t,
                    &PLANT_FIRST,
                    plant_values,
                    &CONTROLLER_FIRST,
                    controller_values,
                    constants,
                );
            }
        }
        gather(
            t,
            &self.plant,
            plant_values,
            &self.controller,
            controller_values,
            constants,
        )
    }
}

/// [`SignalPositions::observation`] with the positions given.
#[inline(always)]
fn gather(
    t: f64,
    plant: &PlantSignals<usize>,
    plant_values: &[f64],
    controller: &ControllerSignals<usize>,
    controller_values: &[f64],
    constants: &PlantConstants<f64>,
) -> Observation {
    let p = |i: usize| plant_values[i];
    let c = |i: usize| controller_values[i];
    Observation {
        t,
        theta: p(plant.theta),
        theta_dot: p(plant.theta_dot),
        q: plant.q.map(p),
        q_dot: plant.q_dot.map(p),
        w_tip: p(plant.w_tip),
        m_eff: p(plant.m_eff),
        m_theta_theta: p(plant.m_theta_theta),
        m_theta_q1: p(plant.m_theta_q1),
        m_q1q1: p(plant.m_q1q1),
        elastic_energy: p(plant.elastic_energy),
        tip_coupling: constants.tip_coupling,
        theta_d: c(controller.theta_d),
        theta_d_dot: c(controller.theta_d_dot),
        u: c(controller.u),
        p: c(controller.p),
        r: c(controller.r),
        m_hat: c(controller.m_hat),
        s_reported: c(controller.s),
        v_reported: c(controller.v),
        s2_reported: c(controller.s2),
        tau2_unapplied: c(controller.tau2_unapplied),
        band: c(controller.band),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_first_in_order_and_elsewhere_give_the_same_observation() {
        let plant_values: Vec<f64> = (0..20).map(|i| f64::from(i) * 1.5).collect();
        let controller_values: Vec<f64> = (0..12).map(|i| 100.0 + f64::from(i)).collect();
        let constants = PlantConstants {
            omega_1: 3.0,
            tip_coupling: 0.25,
        };
        let first_positions = SignalPositions::new(PLANT_FIRST, CONTROLLER_FIRST);
        assert!(first_positions.first);
        let first = first_positions.observation(0.5, &plant_values, &controller_values, &constants);
        assert_eq!(
            (first.theta, first.q[3], first.elastic_energy),
            (0.0, 7.5, 22.5)
        );
        assert_eq!(
            (first.theta_d, first.band, first.tip_coupling),
            (100.0, 110.0, 0.25)
        );
        // The same values one place further on: the positions are not the constant ones.
        let later = |i: usize| Ok::<_, ()>(i + 1);
        let shifted = |values: &[f64]| [&[f64::NAN][..], values].concat();
        let elsewhere_positions = SignalPositions::new(
            PLANT_FIRST.try_map(later).expect("infallible"),
            CONTROLLER_FIRST.try_map(later).expect("infallible"),
        );
        assert!(!elsewhere_positions.first);
        let elsewhere = elsewhere_positions.observation(
            0.5,
            &shifted(&plant_values),
            &shifted(&controller_values),
            &constants,
        );
        assert_eq!(first, elsewhere);
    }
}

//! What an FMU built on this layer declares about itself.
//!
//! An FMU crate provides one `static` [`FmuDefinition`]: its identity, its variable table and a
//! constructor for its [`Model`]. The variable table is the single source of truth: the model
//! description (`modelDescription/*.xml`) is generated from it, the layer checks every value
//! reference, type, causality and calling state against it before the model is asked, and the
//! start values applied at instantiation and reset are the ones it declares.

/// An FMI 2.0 value reference (`fmi2ValueReference`).
pub use fmi2_sys::fmi2ValueReference as ValueReference;
pub use fmi2_sys::{BaseType, Causality, Initial, Variability};

/// Base type of a variable, with its type-specific attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VariableType {
    /// `<Real>`: an `fmi2Real` (f64), read and written with `fmi2GetReal`/`fmi2SetReal`.
    Real {
        /// The `start` attribute, in the variable's `unit`; `None` omits it.
        start: Option<f64>,
        /// The `unit` attribute: the name of a `<Unit>` of the model description (an SI
        /// unit such as `"rad"` or `"N.m"`, see [`crate::units`]); `None` for a
        /// dimensionless quantity.
        unit: Option<&'static str>,
        /// The `min` attribute, in `unit`: a Set of a smaller value is refused; `None`
        /// omits it (no lower bound).
        min: Option<f64>,
        /// The `max` attribute, in `unit`: a Set of a larger value is refused; `None` omits
        /// it (no upper bound).
        max: Option<f64>,
    },
    /// `<Integer>`: an `fmi2Integer` (i32), read and written with
    /// `fmi2GetInteger`/`fmi2SetInteger`.
    Integer {
        /// The `start` attribute; `None` omits it.
        start: Option<i32>,
        /// The `min` attribute: a Set of a smaller value is refused; `None` omits it.
        min: Option<i32>,
        /// The `max` attribute: a Set of a larger value is refused; `None` omits it.
        max: Option<i32>,
    },
    /// `<Boolean>`: an `fmi2Boolean` (`fmi2True`/`fmi2False`), read and written with
    /// `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean {
        /// The `start` attribute; `None` omits it.
        start: Option<bool>,
    },
}

/// One ScalarVariable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// The `name` attribute, the name a master connects by; unique in the table
    /// ([`validate_definition`](crate::validate_definition) reports a duplicate).
    pub name: &'static str,
    /// The `valueReference` attribute: the handle of the Get and Set functions; unique in the
    /// table (no aliases; [`validate_definition`](crate::validate_definition) reports a
    /// duplicate).
    pub value_reference: ValueReference,
    /// The `description` attribute; an empty one is omitted.
    pub description: &'static str,
    /// The `causality` attribute: parameter, input, output, local, independent, ...
    pub causality: Causality,
    /// The `variability` attribute: constant, fixed, tunable, discrete or continuous.
    pub variability: Variability,
    /// The `initial` attribute; `None` omits it and the standard's default for the
    /// (causality, variability) pair applies ([`Variable::effective_initial`]).
    pub initial: Option<Initial>,
    /// The base type and its type-specific attributes (`start`, `unit`, `min`, `max`).
    pub kind: VariableType,
    /// For outputs: the value references of the knowns this output depends on directly at a
    /// communication point or in continuous-time mode (`<Outputs>` `dependencies`): the inputs
    /// (empty: no direct feedthrough) and, when the table declares state derivatives, the
    /// continuous states. For state derivatives: the same for `<Derivatives>`.
    pub output_dependencies: &'static [ValueReference],
    /// For initial unknowns: the knowns (inputs, exact parameters) it depends on in
    /// initialization mode. `None` omits the attribute (depends on all knowns).
    pub initial_dependencies: Option<&'static [ValueReference]>,
    /// For a state derivative: the value reference of the continuous state it is the time
    /// derivative of (the `derivative` attribute, written as that state's index). The state
    /// derivatives, in table order, define the continuous state vector of Model Exchange and
    /// `<ModelStructure><Derivatives>`; a table with any of them offers Model Exchange.
    pub derivative_of: Option<ValueReference>,
    /// The `nominal` attribute of a Real (the typical magnitude, > 0), which
    /// `fmi2GetNominalsOfContinuousStates` reports for a continuous state; `None` omits it
    /// (nominal 1).
    pub nominal: Option<f64>,
}

impl Variable {
    const fn new(
        value_reference: ValueReference,
        name: &'static str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        kind: VariableType,
        description: &'static str,
    ) -> Self {
        Variable {
            name,
            value_reference,
            description,
            causality,
            variability,
            initial,
            kind,
            output_dependencies: &[],
            initial_dependencies: None,
            derivative_of: None,
            nominal: None,
        }
    }

    /// A fixed Real parameter (`causality="parameter" variability="fixed" initial="exact"`).
    pub const fn real_parameter(
        value_reference: ValueReference,
        name: &'static str,
        start: f64,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        Self::new(
            value_reference,
            name,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            VariableType::Real {
                start: Some(start),
                unit,
                min: None,
                max: None,
            },
            description,
        )
    }

    /// A fixed Integer parameter.
    pub const fn integer_parameter(
        value_reference: ValueReference,
        name: &'static str,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::new(
            value_reference,
            name,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            VariableType::Integer {
                start: Some(start),
                min: None,
                max: None,
            },
            description,
        )
    }

    /// A fixed Boolean parameter.
    pub const fn boolean_parameter(
        value_reference: ValueReference,
        name: &'static str,
        start: bool,
        description: &'static str,
    ) -> Self {
        Self::new(
            value_reference,
            name,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            VariableType::Boolean { start: Some(start) },
            description,
        )
    }

    /// A continuous Real input (inputs carry a start value and no `initial`).
    pub const fn real_input(
        value_reference: ValueReference,
        name: &'static str,
        start: f64,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        Self::new(
            value_reference,
            name,
            Causality::Input,
            Variability::Continuous,
            None,
            VariableType::Real {
                start: Some(start),
                unit,
                min: None,
                max: None,
            },
            description,
        )
    }

    /// A continuous Real output, calculated (no start value), without direct feedthrough.
    pub const fn real_output(
        value_reference: ValueReference,
        name: &'static str,
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        Self::new(
            value_reference,
            name,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            VariableType::Real {
                start: None,
                unit,
                min: None,
                max: None,
            },
            description,
        )
    }

    /// The time derivative of the continuous state `state` (a value reference of the same
    /// table): a continuous Real local, calculated, with `derivative` pointing at the state
    /// (FMI 2.0, section 2.2.7), and the derivative's `dependencies` on states and inputs in
    /// `<Derivatives>`.
    pub const fn state_derivative(
        value_reference: ValueReference,
        name: &'static str,
        state: ValueReference,
        dependencies: &'static [ValueReference],
        unit: Option<&'static str>,
        description: &'static str,
    ) -> Self {
        let mut v = Self::new(
            value_reference,
            name,
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
            VariableType::Real {
                start: None,
                unit,
                min: None,
                max: None,
            },
            description,
        );
        v.derivative_of = Some(state);
        v.output_dependencies = dependencies;
        v
    }

    /// A discrete Integer output, calculated.
    pub const fn integer_output(
        value_reference: ValueReference,
        name: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(
            value_reference,
            name,
            Causality::Output,
            Variability::Discrete,
            Some(Initial::Calculated),
            VariableType::Integer {
                start: None,
                min: None,
                max: None,
            },
            description,
        )
    }

    /// Makes a parameter tunable (settable between communication points).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Declares `min`/`max` of a Real or Integer variable (integers take the values truncated).
    pub const fn with_range(mut self, min: f64, max: f64) -> Self {
        self.kind = match self.kind {
            VariableType::Real { start, unit, .. } => VariableType::Real {
                start,
                unit,
                min: Some(min),
                max: Some(max),
            },
            VariableType::Integer { start, .. } => VariableType::Integer {
                start,
                min: Some(min as i32),
                max: Some(max as i32),
            },
            other => other,
        };
        self
    }

    /// Declares the direct dependencies of an output at communication points.
    pub const fn output_depends_on(mut self, inputs: &'static [ValueReference]) -> Self {
        self.output_dependencies = inputs;
        self
    }

    /// Declares the `nominal` of a Real (for a continuous state: what
    /// `fmi2GetNominalsOfContinuousStates` reports).
    pub const fn with_nominal(mut self, nominal: f64) -> Self {
        self.nominal = Some(nominal);
        self
    }

    /// Declares the dependencies of an initial unknown in initialization mode.
    pub const fn initially_depends_on(mut self, knowns: &'static [ValueReference]) -> Self {
        self.initial_dependencies = Some(knowns);
        self
    }

    /// The `initial` in force: the declared one, or the default that FMI 2.0 defines for the
    /// (causality, variability) pair when the attribute is omitted. `None` for inputs, the
    /// independent variable and illegal pairs.
    pub const fn effective_initial(&self) -> Option<Initial> {
        match self.initial {
            Some(initial) => Some(initial),
            None => default_initial(self.causality, self.variability),
        }
    }

    /// The FMI base type this variable is accessed with.
    pub const fn base_type(&self) -> BaseType {
        match self.kind {
            VariableType::Real { .. } => BaseType::Real,
            VariableType::Integer { .. } => BaseType::Integer,
            VariableType::Boolean { .. } => BaseType::Boolean,
        }
    }
}

/// A log category declared in `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogCategory {
    /// The `name` attribute, which `fmi2SetDebugLogging` takes in its `categories`.
    pub name: &'static str,
    /// The `description` attribute.
    pub description: &'static str,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`: the simulation's start time, in s.
    pub start_time: f64,
    /// `stopTime`: the simulation's end time, in s.
    pub stop_time: f64,
    /// `tolerance`: the relative tolerance a master should use (dimensionless).
    pub tolerance: f64,
    /// `stepSize`: the communication step size a master should use, in s.
    pub step_size: f64,
}

/// Everything an FMU built on this layer declares. One `static` per FMU crate.
pub struct FmuDefinition {
    /// `modelIdentifier`: the shared library's file name without extension.
    pub model_identifier: &'static str,
    /// `modelName`: the model's name for people.
    pub model_name: &'static str,
    /// The `description` attribute of `<fmiModelDescription>`.
    pub description: &'static str,
    /// The `guid` attribute; `fmi2Instantiate` refuses any other token.
    pub guid: &'static str,
    /// The `version` attribute: the version of the model (not of FMI).
    pub version: &'static str,
    /// The variable table, in `<ModelVariables>` order: the single source of truth described
    /// in the module documentation.
    pub variables: &'static [Variable],
    /// `<LogCategories>`, in order; `fmi2SetDebugLogging` accepts these names only.
    pub log_categories: &'static [LogCategory],
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
    /// Creates the model. The layer applies the table's start values right after.
    pub new_model: fn() -> Box<dyn Model>,
}

/// Why a model refused a call; the layer logs the message and returns the status.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// `fmi2Discard`: the step could not be completed, the master may retry or stop.
    Discard(String),
    /// `fmi2Error`: the call failed; the instance may be reset, restored or freed.
    Error(String),
}

/// What [`Model::do_step`] returns: `Ok`, or why the step failed, boxed, so that a step that
/// passes returns a null pointer in a register instead of a `Result` of four words through
/// memory (the step is the one call a master makes at every communication point).
pub type StepResult = Result<(), Box<ModelError>>;

/// The value access of a model: one getter and one setter per base type, keyed by value
/// reference. The layer calls these only for value references that the variable table declares
/// with the matching base type, and only in states where the call is allowed; `false`/`None`
/// therefore means the model's switch and the table have drifted apart, which the layer reports
/// as an error. [`fmu_variables!`](crate::fmu_variables) generates this implementation from the
/// table's declarations, so that the two cannot drift apart.
pub trait VariableAccess {
    /// The value of the Real variable `vr`, in its declared unit; `None` if the model has no
    /// such Real.
    fn get_real(&self, vr: ValueReference) -> Option<f64>;
    /// Sets the Real variable `vr` to `value`, in its declared unit (already checked against
    /// `min`, `max` and finiteness); `false` if the model has no such Real.
    fn set_real(&mut self, vr: ValueReference, value: f64) -> bool;
    /// The value of the Integer variable `vr`; `None` if the model has no such Integer.
    fn get_integer(&self, vr: ValueReference) -> Option<i32>;
    /// Sets the Integer variable `vr` to `value` (already checked against `min` and `max`);
    /// `false` if the model has no such Integer.
    fn set_integer(&mut self, vr: ValueReference, value: i32) -> bool;
    /// The value of the Boolean variable `vr`; `None` if the model has no such Boolean.
    fn get_boolean(&self, vr: ValueReference) -> Option<bool>;
    /// Sets the Boolean variable `vr` to `value`; `false` if the model has no such Boolean.
    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> bool;

    /// Reads `vrs` into `out` (as long as `vrs`) with [`VariableAccess::get_real`]; the error
    /// is the first value reference it does not serve. The layer makes one such call per
    /// `fmi2GetReal`, so the model's switch is inlined into this loop instead of being called
    /// through the vtable once per value.
    fn get_reals(&self, vrs: &[ValueReference], out: &mut [f64]) -> Result<(), ValueReference> {
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = self.get_real(vr).ok_or(vr)?;
        }
        Ok(())
    }

    /// Writes `values` to `vrs` with [`VariableAccess::set_real`], in order; the error is the
    /// first value reference it does not accept. One call per `fmi2SetReal`, as
    /// [`VariableAccess::get_reals`].
    fn set_reals(&mut self, vrs: &[ValueReference], values: &[f64]) -> Result<(), ValueReference> {
        for (&vr, &value) in vrs.iter().zip(values) {
            if !self.set_real(vr, value) {
                return Err(vr);
            }
        }
        Ok(())
    }

    /// Where the Real accessor of `vr` is in the model's list of accessors (one per variable,
    /// [`fmu_variables!`](crate::fmu_variables) lists them in declaration order; `hint`, the
    /// variable's position in the table, is looked at first), for the plans of
    /// [`VariableAccess::real_plan`]. `None` (the default, a model without such a list) makes
    /// the layer use `get_reals`/`set_reals`.
    fn real_accessor(&self, _vr: ValueReference, _hint: usize) -> Option<u32> {
        None
    }

    /// The plan of a Get (or, with `writes`, a Set) of the array whose accessor positions
    /// ([`VariableAccess::real_accessor`]) are `positions`, made once for a value-reference
    /// array the master calls with again and again: which values are `f64` fields read or
    /// written in place, in blocks of fields that lie side by side, and which go through their
    /// accessors ([`RealPlan`](crate::table::RealPlan)). `None` (the default) makes the layer
    /// use `get_reals`/`set_reals`.
    fn real_plan(&self, _positions: &[u32], _writes: bool) -> Option<crate::table::RealPlan> {
        None
    }

    /// Reads into `out` by a plan of [`VariableAccess::real_plan`]: no switch over the value
    /// references. The error is the index of the first value not served.
    fn read_reals(&self, _plan: &crate::table::RealPlan, _out: &mut [f64]) -> Result<(), usize> {
        Err(0)
    }

    /// Writes `values` by a plan of [`VariableAccess::real_plan`] made for writing, in order;
    /// the error is the index of the first one not accepted.
    fn write_reals(
        &mut self,
        _plan: &crate::table::RealPlan,
        _values: &[f64],
    ) -> Result<(), usize> {
        Err(0)
    }
}

/// The per-model behaviour behind an [`FmuDefinition`]: its values ([`VariableAccess`]), its
/// initialization, its step and its FMU state. The independent variable (`time`) is answered by
/// the layer with the current communication point and never asked of the model. (`Any`: the
/// layer reads and writes the `f64` fields of a plan in place once `Any::type_id` shows the
/// model is of the type the plan was made for.)
pub trait Model: VariableAccess + Send + std::any::Any {
    /// Validates the parameters and computes the initial state and outputs from the parameters
    /// and inputs at `start_time`. Called by the layer at `fmi2ExitInitializationMode` and, in
    /// initialization mode, before a Get that follows a Set. An invalid parameter is reported as
    /// `ModelError::Error` with a message naming it.
    fn initialize(&mut self, start_time: f64) -> Result<(), ModelError>;

    /// Advances from `current_time` to exactly `current_time + step` (`step > 0`, checked).
    fn do_step(&mut self, current_time: f64, step: f64) -> StepResult;

    /// A deep copy, for `fmi2GetFMUstate`.
    fn clone_box(&self) -> Box<dyn Model>;

    /// Appends the complete model state (parameters, inputs, states, outputs) to `out` in a
    /// portable form (see [`crate::state::StateWriter`]).
    fn serialize_state(&self, out: &mut crate::state::StateWriter);

    /// Restores what [`Model::serialize_state`] wrote.
    fn deserialize_state(
        &mut self,
        input: &mut crate::state::StateReader<'_>,
    ) -> Result<(), ModelError>;

    /// The model's continuous-time interface, if it offers one (a table with state
    /// derivatives requires it): Model Exchange and directional derivatives. `None` by default,
    /// for a Co-Simulation-only model.
    fn continuous(&self) -> Option<&dyn ContinuousModel> {
        None
    }

    /// [`Model::continuous`], mutable.
    fn continuous_mut(&mut self) -> Option<&mut dyn ContinuousModel> {
        None
    }
}

/// A model with its type's `Any::type_id`, taken once when the model is put in: what the
/// layer tests the plan of a Get or Set against on every call before it reads or writes the
/// model's `f64` fields in place ([`crate::table::RealPlan::read_in_place`]), without a
/// virtual call for the type on each. The fields are private, so that the two cannot part:
/// every model an instance runs (at instantiation, `fmi2Reset`, `fmi2SetFMUstate`) comes in
/// through [`ModelBox::new`], which takes the type of the model it is given.
pub struct ModelBox {
    model: Box<dyn Model>,
    type_id: std::any::TypeId,
}

impl ModelBox {
    /// `model` with the type id of the model behind the box (not of the box).
    pub fn new(model: Box<dyn Model>) -> Self {
        let type_id = std::any::Any::type_id(model.as_ref());
        ModelBox { model, type_id }
    }

    /// `Any::type_id` of the model.
    #[inline(always)]
    pub fn type_id(&self) -> std::any::TypeId {
        self.type_id
    }
}

impl std::ops::Deref for ModelBox {
    type Target = dyn Model;
    #[inline(always)]
    fn deref(&self) -> &(dyn Model + 'static) {
        self.model.as_ref()
    }
}

impl std::ops::DerefMut for ModelBox {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut (dyn Model + 'static) {
        self.model.as_mut()
    }
}

/// The continuous-time side of a model whose table declares state derivatives
/// ([`Variable::derivative_of`]): its state vector `x`, in the order of the table's state
/// derivatives, the derivatives `x' = f(t, x, u)`, and the exact partial derivatives of its
/// state derivatives and Real outputs with respect to its states and Real inputs. The layer
/// checks states, lengths, value references and finiteness before it calls these.
pub trait ContinuousModel {
    /// Sets the independent variable `t` (s) that time-dependent terms are evaluated at
    /// (`fmi2SetTime`, and the start time at initialization of a Model Exchange instance).
    /// A Model Exchange instance calls it before anything reads the model; a Co-Simulation
    /// instance never does.
    fn set_time(&mut self, time: f64);

    /// Writes the continuous states into `x` (as long as the state vector).
    fn continuous_states(&self, x: &mut [f64]);

    /// Sets the continuous states from `x` (as long as the state vector, finite).
    fn set_continuous_states(&mut self, x: &[f64]);

    /// Writes the state derivatives `f(t, x, u)` into `dx` (as long as the state vector).
    fn derivatives(&self, dx: &mut [f64]);

    /// `dv_unknown = (d unknowns / d knowns) dv_known`: the directional derivative of the
    /// `unknowns` (state derivatives and Real outputs) along `dv_known` of the `knowns`
    /// (continuous states and Real inputs), exact (FMI 2.0, section 2.1.9). The error names
    /// the first value reference the model has no derivative for.
    fn directional_derivative(
        &self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), ValueReference>;
}

/// Whether FMI 2.0 (section 2.2.7) allows the (causality, variability) pair at all.
pub const fn is_legal_combination(causality: Causality, variability: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    matches!(
        (causality, variability),
        (C::Output | C::Local, V::Constant)
            | (
                C::Parameter | C::CalculatedParameter | C::Local,
                V::Fixed | V::Tunable
            )
            | (C::Input | C::Output | C::Local, V::Discrete | V::Continuous)
            | (C::Independent, V::Continuous)
    )
}

/// The `initial` FMI 2.0 assumes when the attribute is omitted; `None` where none applies.
pub const fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) | (C::Parameter, V::Fixed | V::Tunable) => {
            Some(Initial::Exact)
        }
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable)
        | (C::Output | C::Local, V::Discrete | V::Continuous) => Some(Initial::Calculated),
        _ => None,
    }
}

/// The values of `initial` FMI 2.0 allows for a legal (causality, variability) pair; empty where
/// the attribute must be omitted (inputs, the independent variable) or the pair is illegal.
pub const fn allowed_initials(
    causality: Causality,
    variability: Variability,
) -> &'static [Initial] {
    use Causality as C;
    use Variability as V;
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) | (C::Parameter, V::Fixed | V::Tunable) => {
            &[Initial::Exact]
        }
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => {
            &[Initial::Calculated, Initial::Approx]
        }
        (C::Output | C::Local, V::Discrete | V::Continuous) => {
            &[Initial::Calculated, Initial::Exact, Initial::Approx]
        }
        _ => &[],
    }
}

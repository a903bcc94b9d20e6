//! A system checked against its FMUs' model descriptions before anything runs: connections
//! (both ends exist, `output -> input`, the same type, Real, Integer or Boolean, one source
//! per input), parameters (existence, causality, value type), recorded variables, and the
//! Gauss-Seidel step order.

use std::collections::BTreeSet;

use crate::import::{BaseType, Causality, Fmu, ModelDescription, VariableInfo};
use crate::master::wiring::{setting, Setting};
use crate::scenario::Coupling;

use super::error::SystemError;
use super::{split_endpoint, System};

/// The value type of an exchanged or recorded variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// A Real, passed with `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// An Integer or Enumeration, passed with `fmi2GetInteger`/`fmi2SetInteger`.
    Integer,
    /// A Boolean, passed with `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
}

impl Kind {
    fn of(base: BaseType) -> Option<Self> {
        match base {
            BaseType::Real => Some(Self::Real),
            BaseType::Integer | BaseType::Enumeration => Some(Self::Integer),
            BaseType::Boolean => Some(Self::Boolean),
            BaseType::String => None,
        }
    }
}

/// Value references of the variables of one type passed from one instance to another.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Channel {
    /// The outputs read from the source instance, in connection order.
    pub sources: Vec<u32>,
    /// The inputs of the target instance they are written to, one per source.
    pub targets: Vec<u32>,
}

/// Everything passed from instance `from` to instance `to`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Transfer {
    /// The source instance's index in the system's `instances`.
    pub from: usize,
    /// The target instance's index in the system's `instances`.
    pub to: usize,
    /// The Real variables passed.
    pub real: Channel,
    /// The Integer (and Enumeration) variables passed.
    pub integer: Channel,
    /// The Boolean variables passed.
    pub boolean: Channel,
}

impl Transfer {
    fn channel(&mut self, kind: Kind) -> &mut Channel {
        match kind {
            Kind::Real => &mut self.real,
            Kind::Integer => &mut self.integer,
            Kind::Boolean => &mut self.boolean,
        }
    }
}

/// One recorded column: the instance, the type and the value reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The instance's index in the system's `instances`.
    pub instance: usize,
    /// The variable's value type, which picks the `fmi2Get*` function.
    pub kind: Kind,
    /// The variable's value reference in that instance's FMU.
    pub vr: u32,
}

/// The resolved system.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemWiring {
    /// One entry per (source instance, target instance) pair, in the order the connections
    /// first name it.
    pub transfers: Vec<Transfer>,
    /// Per instance, the parameters to set before initialization.
    pub settings: Vec<Vec<Setting>>,
    /// Recorded columns after `time`: every instance's outputs (Real, Integer, Boolean, in
    /// model-description order), then the system's `record`.
    pub columns: Vec<String>,
    /// The variable read for each of `columns` after `time`, in the same order.
    pub recorded: Vec<Column>,
    /// The Gauss-Seidel step order, as instance indices.
    pub order: Vec<usize>,
}

/// Instance `index` of the system and its opened FMU.
struct Instances<'a> {
    system: &'a System,
    fmus: &'a [Fmu],
}

impl Instances<'_> {
    fn index(&self, name: &str, where_: &str) -> Result<usize, SystemError> {
        self.system
            .instances
            .iter()
            .position(|i| i.name == name)
            .ok_or_else(|| SystemError::UnknownInstance {
                instance: name.to_string(),
                where_: where_.to_string(),
            })
    }

    fn error(&self, instance: usize, name: &str, where_: &str, reason: String) -> SystemError {
        let spec = &self.system.instances[instance];
        SystemError::Variable {
            fmu: spec.fmu.clone(),
            instance: spec.name.clone(),
            name: name.to_string(),
            where_: where_.to_string(),
            reason,
        }
    }

    fn lookup(
        &self,
        instance: usize,
        name: &str,
        where_: &str,
    ) -> Result<VariableInfo, SystemError> {
        let fmu = &self.fmus[instance];
        fmu.variable(name).ok_or_else(|| {
            self.error(
                instance,
                name,
                where_,
                format!(
                    "model \"{}\" has no such variable",
                    fmu.model_description().model_name
                ),
            )
        })
    }

    /// The instance and variable of `"instance.variable"`.
    fn endpoint<'e>(
        &self,
        endpoint: &'e str,
        where_: &str,
    ) -> Result<(usize, &'e str), SystemError> {
        let (instance, variable) =
            split_endpoint(endpoint).ok_or_else(|| SystemError::BadEndpoint {
                endpoint: endpoint.to_string(),
                where_: where_.to_string(),
            })?;
        Ok((self.index(instance, where_)?, variable))
    }
}

/// Whether some output of `description` depends directly on the input called `input`
/// (ModelStructure/Outputs: `dependencies` lists it, or the attribute is absent, which means
/// every input).
pub fn has_feedthrough(description: &ModelDescription, input: &str) -> bool {
    let input_index = description
        .model_variables
        .iter()
        .position(|v| v.name == input && v.causality == Causality::Input)
        .map(|i| i + 1);
    description
        .model_structure
        .outputs
        .iter()
        .any(|unknown| match &unknown.dependencies {
            None => true,
            Some(deps) => input_index.is_some_and(|i| deps.contains(&i)),
        })
}

/// The Gauss-Seidel step order: the given one, else a topological order of the graph with an
/// edge `a -> b` for every connection `a.y -> b.u` into an input `u` that some output of `b`
/// depends on directly ([`has_feedthrough`]), ties broken by the order of the instances. A
/// cycle of such edges without a given order is an error naming it (for Gauss-Seidel; Jacobi
/// then exchanges in the instances' order).
pub fn step_order(system: &System, edges: &[(usize, usize)]) -> Result<Vec<usize>, SystemError> {
    let names: Vec<&str> = system.instances.iter().map(|i| i.name.as_str()).collect();
    if let Some(order) = &system.order {
        return Ok(order
            .iter()
            .filter_map(|n| names.iter().position(|m| m == n))
            .collect());
    }
    let n = names.len();
    let edges: BTreeSet<(usize, usize)> = edges.iter().copied().filter(|(a, b)| a != b).collect();
    let mut placed = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let ready =
            (0..n).find(|&b| !placed[b] && !edges.iter().any(|&(a, to)| to == b && !placed[a]));
        match ready {
            Some(b) => {
                placed[b] = true;
                order.push(b);
            }
            None => {
                // Every unplaced instance has an unplaced predecessor: walk back to a repeat.
                let mut path = vec![(0..n).find(|&i| !placed[i]).unwrap_or(0)];
                loop {
                    let last = path[path.len() - 1];
                    let Some(&(pred, _)) = edges.iter().find(|&&(a, b)| b == last && !placed[a])
                    else {
                        break;
                    };
                    if let Some(at) = path.iter().position(|&p| p == pred) {
                        // The walk went backwards along the edges: reversed, it runs forwards
                        // and closes at its first instance.
                        let mut cycle: Vec<&str> =
                            path[at..].iter().rev().map(|&i| names[i]).collect();
                        cycle.push(cycle[0]);
                        return Err(SystemError::Cycle {
                            system: system.name.clone(),
                            cycle: cycle.join(" -> "),
                        });
                    }
                    path.push(pred);
                }
                return Err(SystemError::Cycle {
                    system: system.name.clone(),
                    cycle: names.join(", "),
                });
            }
        }
    }
    Ok(order)
}

impl SystemWiring {
    /// Checks `system` against `fmus` (one per instance, in order); the first problem is
    /// returned, naming the instance, its FMU file, the variable and where the system uses it.
    pub fn resolve(system: &System, fmus: &[Fmu]) -> Result<Self, SystemError> {
        let all = Instances { system, fmus };
        let mut transfers: Vec<Transfer> = Vec::new();
        let mut targets = BTreeSet::new();
        let mut edges = Vec::new();
        for [from, to] in &system.connections {
            let where_ = format!("connection {from} -> {to}");
            let (a, y) = all.endpoint(from, &where_)?;
            let (b, u) = all.endpoint(to, &where_)?;
            let source = all.lookup(a, y, &where_)?;
            let target = all.lookup(b, u, &where_)?;
            if source.causality != Causality::Output {
                return Err(all.error(
                    a,
                    y,
                    &where_,
                    format!(
                        "has causality {}, a connection starts at an output",
                        source.causality
                    ),
                ));
            }
            if target.causality != Causality::Input {
                return Err(all.error(
                    b,
                    u,
                    &where_,
                    format!(
                        "has causality {}, a connection ends at an input",
                        target.causality
                    ),
                ));
            }
            let kind = Kind::of(source.base_type).ok_or_else(|| {
                all.error(
                    a,
                    y,
                    &where_,
                    "is String, only Real, Integer and Boolean variables can be connected".into(),
                )
            })?;
            if Kind::of(target.base_type) != Some(kind) {
                return Err(SystemError::Connection {
                    from: from.clone(),
                    to: to.clone(),
                    reason: format!(
                        "{from} is {} but {to} is {}",
                        source.base_type, target.base_type
                    ),
                });
            }
            // Value references are unique per type only.
            if !targets.insert((b, kind, target.value_reference)) {
                return Err(SystemError::Connection {
                    from: from.clone(),
                    to: to.clone(),
                    reason: format!("{to} is already connected"),
                });
            }
            if has_feedthrough(fmus[b].model_description(), u) {
                edges.push((a, b));
            }
            let at = match transfers.iter().position(|t| t.from == a && t.to == b) {
                Some(at) => at,
                None => {
                    transfers.push(Transfer {
                        from: a,
                        to: b,
                        real: Channel::default(),
                        integer: Channel::default(),
                        boolean: Channel::default(),
                    });
                    transfers.len() - 1
                }
            };
            let channel = transfers[at].channel(kind);
            channel.sources.push(source.value_reference);
            channel.targets.push(target.value_reference);
        }
        let mut settings = Vec::with_capacity(fmus.len());
        for (index, spec) in system.instances.iter().enumerate() {
            let mut list = Vec::new();
            for (name, value) in &spec.parameters {
                let where_ = "parameter";
                let info = all.lookup(index, name, where_)?;
                if !matches!(info.causality, Causality::Parameter | Causality::Input) {
                    return Err(all.error(
                        index,
                        name,
                        where_,
                        format!(
                            "has causality {}, only parameters and inputs can be set",
                            info.causality
                        ),
                    ));
                }
                list.push(setting(&info, *value).map_err(|r| all.error(index, name, where_, r))?);
            }
            settings.push(list);
        }
        let mut columns = Vec::new();
        let mut recorded = Vec::new();
        let mut seen = BTreeSet::new();
        for (index, fmu) in fmus.iter().enumerate() {
            for variable in &fmu.model_description().model_variables {
                let Some(kind) = Kind::of(variable.kind.base_type()) else {
                    continue;
                };
                if variable.causality == Causality::Output {
                    let name = format!("{}.{}", system.instances[index].name, variable.name);
                    if seen.insert(name.clone()) {
                        columns.push(name);
                        recorded.push(Column {
                            instance: index,
                            kind,
                            vr: variable.value_reference,
                        });
                    }
                }
            }
        }
        for name in &system.record {
            let where_ = "recorded variable";
            let (index, variable) = all.endpoint(name, where_)?;
            let info = all.lookup(index, variable, where_)?;
            let kind = Kind::of(info.base_type).ok_or_else(|| {
                all.error(
                    index,
                    variable,
                    where_,
                    "is String, only Real, Integer and Boolean variables can be recorded".into(),
                )
            })?;
            if seen.insert(name.clone()) {
                columns.push(name.clone());
                recorded.push(Column {
                    instance: index,
                    kind,
                    vr: info.value_reference,
                });
            }
        }
        let order = match step_order(system, &edges) {
            // Jacobi steps every instance on the previous point's inputs: a cycle only sets the
            // order of the initial exchange, which is then that of the instances.
            Err(SystemError::Cycle { .. }) if system.coupling == Coupling::Jacobi => {
                (0..fmus.len()).collect()
            }
            other => other?,
        };
        Ok(Self {
            transfers,
            settings,
            columns,
            recorded,
            order,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::InstanceSpec;

    fn system(names: &[&str], order: Option<&[&str]>) -> System {
        System {
            name: "s".into(),
            description: String::new(),
            instances: names
                .iter()
                .map(|n| InstanceSpec {
                    name: n.to_string(),
                    fmu: format!("{n}.fmu").into(),
                    parameters: Default::default(),
                })
                .collect(),
            connections: Vec::new(),
            order: order.map(|o| o.iter().map(|s| s.to_string()).collect()),
            start: 0.0,
            stop: 1.0,
            step: 0.1,
            coupling: Default::default(),
            output_interval: None,
            record: Vec::new(),
            reference: None,
            bounds: Default::default(),
            checks: Default::default(),
            settle_time: None,
        }
    }

    #[test]
    fn the_order_follows_feedthrough_edges_and_instance_order() {
        let s = system(&["a", "b", "c"], None);
        assert_eq!(step_order(&s, &[]).unwrap(), vec![0, 1, 2]);
        assert_eq!(step_order(&s, &[(2, 0), (1, 1)]).unwrap(), vec![1, 2, 0]);
        assert_eq!(step_order(&s, &[(2, 1), (1, 0)]).unwrap(), vec![2, 1, 0]);
    }

    #[test]
    fn a_cycle_is_named_unless_an_order_is_given() {
        let s = system(&["a", "b", "c"], None);
        let e = step_order(&s, &[(0, 1), (1, 2), (2, 1)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("cycle of direct feedthrough (b -> c -> b)") || e.contains("(c -> b -> c)"),
            "{e}"
        );
        let given = system(&["a", "b", "c"], Some(&["c", "a", "b"]));
        assert_eq!(
            step_order(&given, &[(0, 1), (1, 0)]).unwrap(),
            vec![2, 0, 1]
        );
    }
}

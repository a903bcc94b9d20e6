//! The value reference -> variable-table position lookup that every Get and Set makes: a dense
//! array when the value references are small (as in both FMUs here), a sorted list searched by
//! bisection otherwise. No hashing and no allocation per call.

use crate::definition::{ValueReference, Variable};

/// Value references below this are looked up in a dense array.
const DENSE_LIMIT: ValueReference = 1 << 16;
const ABSENT: u32 = u32::MAX;

#[derive(Clone, Debug)]
pub struct VariableIndex {
    dense: Vec<u32>,
    sparse: Vec<(ValueReference, u32)>,
}

impl VariableIndex {
    /// The index of `variables`; a value reference listed twice keeps its first position
    /// (`validate_definition` reports the duplicate).
    pub fn new(variables: &[Variable]) -> Self {
        let max = variables
            .iter()
            .map(|v| v.value_reference)
            .max()
            .unwrap_or(0);
        let mut index = VariableIndex {
            dense: Vec::new(),
            sparse: Vec::new(),
        };
        if max < DENSE_LIMIT {
            index.dense = vec![ABSENT; max as usize + 1];
            for (position, v) in variables.iter().enumerate().rev() {
                index.dense[v.value_reference as usize] = position as u32;
            }
        } else {
            index.sparse = variables
                .iter()
                .enumerate()
                .map(|(position, v)| (v.value_reference, position as u32))
                .collect();
            index.sparse.sort_by_key(|&(vr, position)| (vr, position));
            index.sparse.dedup_by_key(|&mut (vr, _)| vr);
        }
        index
    }

    /// The table position of `vr`, if it is declared.
    #[inline]
    pub fn get(&self, vr: ValueReference) -> Option<usize> {
        if self.sparse.is_empty() {
            match self.dense.get(vr as usize) {
                Some(&position) if position != ABSENT => Some(position as usize),
                _ => None,
            }
        } else {
            self.sparse
                .binary_search_by_key(&vr, |&(vr, _)| vr)
                .ok()
                .map(|i| self.sparse[i].1 as usize)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(vrs: &[ValueReference]) -> Vec<Variable> {
        vrs.iter()
            .map(|&vr| Variable::real_output(vr, "x", None, ""))
            .collect()
    }

    #[test]
    fn finds_declared_and_refuses_undeclared_value_references() {
        for vrs in [vec![5, 0, 200, 7], vec![70_000, 3, 1 << 30]] {
            let variables = table(&vrs);
            let index = VariableIndex::new(&variables);
            for (position, &vr) in vrs.iter().enumerate() {
                assert_eq!(index.get(vr), Some(position), "vr {vr} in {vrs:?}");
            }
            for vr in [1, 4, 6, 199, 201, 69_999, u32::MAX] {
                assert_eq!(index.get(vr), None, "vr {vr} in {vrs:?}");
            }
        }
    }

    #[test]
    fn a_duplicate_keeps_its_first_position() {
        let variables = table(&[9, 9]);
        assert_eq!(VariableIndex::new(&variables).get(9), Some(0));
        let variables = table(&[1 << 20, 1 << 20]);
        assert_eq!(VariableIndex::new(&variables).get(1 << 20), Some(0));
    }
}

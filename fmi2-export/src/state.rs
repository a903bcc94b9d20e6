//! Portable encoding of FMU states for `fmi2SerializeFMUstate`: little-endian fixed-width fields,
//! no pointers, read back with bounds checks so that a truncated or foreign buffer is an error.

use crate::definition::ModelError;

/// Appends fields to a byte buffer.
#[derive(Debug, Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn f64(&mut self, value: f64) {
        self.bytes.extend_from_slice(&value.to_bits().to_le_bytes());
    }

    pub fn f64s(&mut self, values: &[f64]) {
        values.iter().for_each(|&v| self.f64(v));
    }

    pub fn u32(&mut self, value: u32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub fn u64(&mut self, value: u64) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub fn i32(&mut self, value: i32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub fn bool(&mut self, value: bool) {
        self.bytes.push(u8::from(value));
    }

    pub fn bytes(&mut self, value: &[u8]) {
        self.bytes.extend_from_slice(value);
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }
}

/// Reads fields written by [`StateWriter`], failing on a short buffer.
#[derive(Debug)]
pub struct StateReader<'a> {
    bytes: &'a [u8],
}

impl<'a> StateReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        StateReader { bytes }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], ModelError> {
        if self.bytes.len() < N {
            return Err(ModelError::Error(format!(
                "serialized FMU state is truncated: needed {N} more bytes, {} left",
                self.bytes.len()
            )));
        }
        let (head, tail) = self.bytes.split_at(N);
        self.bytes = tail;
        let mut out = [0u8; N];
        out.copy_from_slice(head);
        Ok(out)
    }

    pub fn f64(&mut self) -> Result<f64, ModelError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.take()?)))
    }

    pub fn f64s(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        for v in out.iter_mut() {
            *v = self.f64()?;
        }
        Ok(())
    }

    pub fn u32(&mut self) -> Result<u32, ModelError> {
        Ok(u32::from_le_bytes(self.take()?))
    }

    pub fn u64(&mut self) -> Result<u64, ModelError> {
        Ok(u64::from_le_bytes(self.take()?))
    }

    pub fn i32(&mut self) -> Result<i32, ModelError> {
        Ok(i32::from_le_bytes(self.take()?))
    }

    pub fn bool(&mut self) -> Result<bool, ModelError> {
        match self.take::<1>()?[0] {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(ModelError::Error(format!(
                "serialized FMU state holds {other} where a Boolean (0 or 1) belongs"
            ))),
        }
    }

    /// Takes `len` raw bytes.
    pub fn bytes(&mut self, len: usize) -> Result<&'a [u8], ModelError> {
        if self.bytes.len() < len {
            return Err(ModelError::Error(format!(
                "serialized FMU state is truncated: needed {len} more bytes, {} left",
                self.bytes.len()
            )));
        }
        let (head, tail) = self.bytes.split_at(len);
        self.bytes = tail;
        Ok(head)
    }

    pub fn remaining(&self) -> usize {
        self.bytes.len()
    }
}

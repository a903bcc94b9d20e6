//! Portable encoding of FMU states for `fmi2SerializeFMUstate`: little-endian fixed-width fields,
//! no pointers, read back with bounds checks so that a truncated or foreign buffer is an error.

use crate::definition::ModelError;

/// Appends fields to a byte buffer.
#[derive(Debug, Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `value` as its 8 IEEE 754 bytes, little-endian (bit-exact: NaN payloads and
    /// -0 survive).
    pub fn f64(&mut self, value: f64) {
        self.bytes.extend_from_slice(&value.to_bits().to_le_bytes());
    }

    /// Appends each of `values` as [`StateWriter::f64`] does, in order, without a length
    /// (the reader must know it).
    pub fn f64s(&mut self, values: &[f64]) {
        values.iter().for_each(|&v| self.f64(v));
    }

    /// Appends `value` as 4 bytes, little-endian.
    pub fn u32(&mut self, value: u32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Appends `value` as 8 bytes, little-endian.
    pub fn u64(&mut self, value: u64) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Appends `value` as 4 bytes, little-endian two's complement.
    pub fn i32(&mut self, value: i32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Appends `value` as one byte, 1 or 0.
    pub fn bool(&mut self, value: bool) {
        self.bytes.push(u8::from(value));
    }

    /// Appends `value` as it is, without a length.
    pub fn bytes(&mut self, value: &[u8]) {
        self.bytes.extend_from_slice(value);
    }

    /// The bytes written so far.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    /// The number of bytes written so far.
    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    /// Whether nothing has been written yet.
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
    /// A reader at the start of `bytes`.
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

    /// The next 8 bytes as the f64 [`StateWriter::f64`] wrote; an error if fewer are left.
    pub fn f64(&mut self) -> Result<f64, ModelError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.take()?)))
    }

    /// Fills `out` with as many values as it is long, as [`StateReader::f64`] reads them.
    pub fn f64s(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        for v in out.iter_mut() {
            *v = self.f64()?;
        }
        Ok(())
    }

    /// The next 4 bytes as a little-endian u32; an error if fewer are left.
    pub fn u32(&mut self) -> Result<u32, ModelError> {
        Ok(u32::from_le_bytes(self.take()?))
    }

    /// The next 8 bytes as a little-endian u64; an error if fewer are left.
    pub fn u64(&mut self) -> Result<u64, ModelError> {
        Ok(u64::from_le_bytes(self.take()?))
    }

    /// The next 4 bytes as a little-endian i32; an error if fewer are left.
    pub fn i32(&mut self) -> Result<i32, ModelError> {
        Ok(i32::from_le_bytes(self.take()?))
    }

    /// The next byte as a Boolean; an error if none is left or it is neither 0 nor 1.
    pub fn bool(&mut self) -> Result<bool, ModelError> {
        match self.take::<1>()?[0] {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(ModelError::Error(format!(
                "serialized FMU state holds {other} where a Boolean (0 or 1) belongs"
            ))),
        }
    }

    /// Takes the next `len` bytes as they are; an error if fewer are left.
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

    /// The number of bytes not yet read (0 once a state has been read completely).
    pub fn remaining(&self) -> usize {
        self.bytes.len()
    }
}

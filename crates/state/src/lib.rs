//! Run state persistence: each stateful component (a stepper, a statistics
//! accumulator, the recorder) implements [`Persist`] with one function that
//! visits its fields by name, and the same function both saves and restores
//! them, depending on the [`StateVisitor`] it is given. Values are named
//! `f64`/`u64` arrays kept bit for bit (never printed and parsed back), so a
//! restored run continues exactly where the saved one stood.
//!
//! [`StateRecord`] is the saved form (name → array); [`Save`] fills one,
//! [`Restore`] reads one back and fails naming the entry that is missing or
//! has the wrong length. Names are scoped with [`Scoped`]
//! (`stepper/u`, `recorder/statistics/wob/sum`). The store crate writes a
//! record to HDF5 (checkpoint files and a run file's `/restart` group).

use std::collections::BTreeMap;

/// Why a state could not be restored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    #[error("the saved state has no entry {0}")]
    Missing(String),
    #[error("the saved state's {name} has {found} values where this run has {expected}")]
    Length { name: String, expected: usize, found: usize },
    #[error("the saved state's {name} is {found:e} where this run has {expected:e}")]
    Mismatch { name: String, expected: f64, found: f64 },
    #[error("the saved state's {name} holds {kind} values")]
    Kind { name: String, kind: &'static str },
}

/// One saved array.
#[derive(Debug, Clone, PartialEq)]
pub enum StateArray {
    F64(Vec<f64>),
    U64(Vec<u64>),
}

/// A saved state: named arrays, sorted by name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StateRecord {
    pub entries: BTreeMap<String, StateArray>,
}

impl StateRecord {
    /// The entries under `prefix/` (the prefix removed), e.g. a stepper's state alone.
    pub fn subset(&self, prefix: &str) -> StateRecord {
        let head = format!("{prefix}/");
        let entries = self
            .entries
            .iter()
            .filter_map(|(name, array)| name.strip_prefix(&head).map(|rest| (rest.to_string(), array.clone())))
            .collect();
        StateRecord { entries }
    }
}

/// What a component's [`Persist::persist`] is given: saves or restores each
/// named field it is shown.
pub trait StateVisitor {
    /// A fixed-length array: saved as is, or overwritten from the record
    /// (which must hold exactly `values.len()` values).
    fn f64s(&mut self, name: &str, values: &mut [f64]) -> Result<(), StateError>;
    /// As [`Self::f64s`] for integers.
    fn u64s(&mut self, name: &str, values: &mut [u64]) -> Result<(), StateError>;
    /// A variable-length array: saved, or replaced by the record's.
    fn f64_vec(&mut self, name: &str, values: &mut Vec<f64>) -> Result<(), StateError>;
    /// A value the state must agree with but does not set (a time step):
    /// saved, or compared bit for bit on restore.
    fn constant(&mut self, name: &str, value: f64) -> Result<(), StateError>;
    /// Whether this visitor writes into the components.
    fn restoring(&self) -> bool;
}

/// Helpers over any visitor for scalars, flags and options.
pub trait VisitorExt: StateVisitor {
    fn f64(&mut self, name: &str, value: &mut f64) -> Result<(), StateError> {
        self.f64s(name, std::slice::from_mut(value))
    }
    fn u64(&mut self, name: &str, value: &mut u64) -> Result<(), StateError> {
        self.u64s(name, std::slice::from_mut(value))
    }
    fn usize(&mut self, name: &str, value: &mut usize) -> Result<(), StateError> {
        let mut wide = *value as u64;
        self.u64(name, &mut wide)?;
        *value = wide as usize;
        Ok(())
    }
    fn i64(&mut self, name: &str, value: &mut i64) -> Result<(), StateError> {
        let mut bits = *value as u64;
        self.u64(name, &mut bits)?;
        *value = bits as i64;
        Ok(())
    }
    fn bool(&mut self, name: &str, value: &mut bool) -> Result<(), StateError> {
        let mut flag = u64::from(*value);
        self.u64(name, &mut flag)?;
        *value = flag != 0;
        Ok(())
    }
    /// `None` is saved as an empty array, `Some(x)` as `[x]`.
    fn option_f64(&mut self, name: &str, value: &mut Option<f64>) -> Result<(), StateError> {
        let mut values: Vec<f64> = value.iter().copied().collect();
        self.f64_vec(name, &mut values)?;
        *value = values.first().copied();
        Ok(())
    }
}

impl<V: StateVisitor + ?Sized> VisitorExt for V {}

/// A component whose state can be saved and restored.
pub trait Persist {
    /// Shows every field of the state to `state` by name. One function for
    /// both directions: a saving visitor reads the fields, a restoring one
    /// writes them. Anything derived from the fields is recomputed here
    /// after they are visited.
    fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError>;
}

/// Visits `component` with its names under `scope/` (for `dyn` visitors).
pub fn scoped(state: &mut dyn StateVisitor, scope: &str, component: &mut dyn Persist) -> Result<(), StateError> {
    component.persist(&mut Scoped { inner: state, scope })
}

/// A visitor that puts `scope/` before every name.
pub struct Scoped<'a> {
    inner: &'a mut dyn StateVisitor,
    scope: &'a str,
}

impl Scoped<'_> {
    fn name(&self, name: &str) -> String {
        format!("{}/{name}", self.scope)
    }
}

impl StateVisitor for Scoped<'_> {
    fn f64s(&mut self, name: &str, values: &mut [f64]) -> Result<(), StateError> {
        let name = self.name(name);
        self.inner.f64s(&name, values)
    }
    fn u64s(&mut self, name: &str, values: &mut [u64]) -> Result<(), StateError> {
        let name = self.name(name);
        self.inner.u64s(&name, values)
    }
    fn f64_vec(&mut self, name: &str, values: &mut Vec<f64>) -> Result<(), StateError> {
        let name = self.name(name);
        self.inner.f64_vec(&name, values)
    }
    fn constant(&mut self, name: &str, value: f64) -> Result<(), StateError> {
        let name = self.name(name);
        self.inner.constant(&name, value)
    }
    fn restoring(&self) -> bool {
        self.inner.restoring()
    }
}

/// Saves what it is shown into a [`StateRecord`].
#[derive(Debug, Default)]
pub struct Save {
    pub record: StateRecord,
}

impl StateVisitor for Save {
    fn f64s(&mut self, name: &str, values: &mut [f64]) -> Result<(), StateError> {
        self.record.entries.insert(name.to_string(), StateArray::F64(values.to_vec()));
        Ok(())
    }
    fn u64s(&mut self, name: &str, values: &mut [u64]) -> Result<(), StateError> {
        self.record.entries.insert(name.to_string(), StateArray::U64(values.to_vec()));
        Ok(())
    }
    fn f64_vec(&mut self, name: &str, values: &mut Vec<f64>) -> Result<(), StateError> {
        self.f64s(name, values)
    }
    fn constant(&mut self, name: &str, value: f64) -> Result<(), StateError> {
        self.f64s(name, &mut [value])
    }
    fn restoring(&self) -> bool {
        false
    }
}

/// Restores what it is shown from a [`StateRecord`].
#[derive(Debug)]
pub struct Restore<'a> {
    pub record: &'a StateRecord,
}

impl Restore<'_> {
    fn f64_entry(&self, name: &str) -> Result<&[f64], StateError> {
        match self.record.entries.get(name) {
            Some(StateArray::F64(values)) => Ok(values),
            Some(StateArray::U64(_)) => Err(StateError::Kind { name: name.into(), kind: "integer" }),
            None => Err(StateError::Missing(name.into())),
        }
    }
}

fn same_length(name: &str, expected: usize, found: usize) -> Result<(), StateError> {
    if expected == found {
        Ok(())
    } else {
        Err(StateError::Length { name: name.into(), expected, found })
    }
}

impl StateVisitor for Restore<'_> {
    fn f64s(&mut self, name: &str, values: &mut [f64]) -> Result<(), StateError> {
        let saved = self.f64_entry(name)?;
        same_length(name, values.len(), saved.len())?;
        values.copy_from_slice(saved);
        Ok(())
    }
    fn u64s(&mut self, name: &str, values: &mut [u64]) -> Result<(), StateError> {
        let saved = match self.record.entries.get(name) {
            Some(StateArray::U64(values)) => values,
            Some(StateArray::F64(_)) => return Err(StateError::Kind { name: name.into(), kind: "floating-point" }),
            None => return Err(StateError::Missing(name.into())),
        };
        same_length(name, values.len(), saved.len())?;
        values.copy_from_slice(saved);
        Ok(())
    }
    fn f64_vec(&mut self, name: &str, values: &mut Vec<f64>) -> Result<(), StateError> {
        let saved = self.f64_entry(name)?;
        values.clear();
        values.extend_from_slice(saved);
        Ok(())
    }
    fn constant(&mut self, name: &str, value: f64) -> Result<(), StateError> {
        let saved = self.f64_entry(name)?;
        same_length(name, 1, saved.len())?;
        if saved[0].to_bits() != value.to_bits() {
            return Err(StateError::Mismatch { name: name.into(), expected: value, found: saved[0] });
        }
        Ok(())
    }
    fn restoring(&self) -> bool {
        true
    }
}

/// Saves `component`'s state.
pub fn save(component: &mut dyn Persist) -> Result<StateRecord, StateError> {
    let mut visitor = Save::default();
    component.persist(&mut visitor)?;
    Ok(visitor.record)
}

/// Restores `component`'s state from `record`.
pub fn restore(component: &mut dyn Persist, record: &StateRecord) -> Result<(), StateError> {
    component.persist(&mut Restore { record })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Body {
        position: Vec<f64>,
        step: u64,
        flag: bool,
        first: Option<f64>,
        dt: f64,
    }

    impl Persist for Body {
        fn persist(&mut self, state: &mut dyn StateVisitor) -> Result<(), StateError> {
            state.f64s("position", &mut self.position)?;
            state.u64("step", &mut self.step)?;
            state.bool("flag", &mut self.flag)?;
            state.option_f64("first", &mut self.first)?;
            state.constant("dt", self.dt)
        }
    }

    #[test]
    fn a_restored_state_is_bit_for_bit_the_saved_one() {
        // Values whose decimal text would not round-trip through a short print.
        let mut saved = Body {
            position: vec![0.1 + 0.2, -0.0, f64::MIN_POSITIVE / 3.0],
            step: 7,
            flag: true,
            first: Some(1.0 / 3.0),
            dt: 1e-4,
        };
        let record = save(&mut saved).unwrap();
        let mut fresh = Body { position: vec![0.0; 3], step: 0, flag: false, first: None, dt: 1e-4 };
        restore(&mut fresh, &record).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fresh.position), bits(&saved.position));
        assert_eq!((fresh.step, fresh.flag, fresh.first.map(f64::to_bits)), (7, true, Some((1.0f64 / 3.0).to_bits())));
    }

    #[test]
    fn restoring_names_what_does_not_fit() {
        let mut saved = Body { position: vec![1.0; 3], step: 1, flag: false, first: None, dt: 1e-4 };
        let record = save(&mut saved).unwrap();
        let mut longer = Body { position: vec![0.0; 4], step: 0, flag: false, first: None, dt: 1e-4 };
        assert_eq!(
            restore(&mut longer, &record),
            Err(StateError::Length { name: "position".into(), expected: 4, found: 3 })
        );
        let mut other_dt = Body { position: vec![0.0; 3], step: 0, flag: false, first: None, dt: 2e-4 };
        assert!(matches!(restore(&mut other_dt, &record), Err(StateError::Mismatch { .. })));
        let mut scoped_record = StateRecord::default();
        scoped_record.entries.insert("body/step".into(), StateArray::U64(vec![3]));
        assert_eq!(scoped_record.subset("body").entries.len(), 1);
        let mut missing = Body { position: vec![0.0; 3], step: 0, flag: false, first: None, dt: 1e-4 };
        assert_eq!(restore(&mut missing, &scoped_record.subset("body")), Err(StateError::Missing("position".into())));
    }
}

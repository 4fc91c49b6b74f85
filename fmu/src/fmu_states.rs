//! The FMU states an instance hands out (`fmi2FMUstate`, `fmi3FMUState`): snapshots of the
//! state machine state and the model, owned by the instance and named by their address. Both
//! shells ([`crate::fmi2`], [`crate::fmi3`]) keep theirs here; each names its own errors.

use std::collections::HashMap;

/// An in-memory FMU state: the state machine state `S` and the model `M` at the snapshot.
#[derive(Debug, Clone)]
pub struct SavedState<S, M> {
    /// The state machine state at the time of the snapshot.
    pub state: S,
    /// The model at that time.
    pub model: M,
}

impl<S: Copy, M: Clone> SavedState<S, M> {
    /// Put the snapshot back: `state` and `model` become copies of it.
    pub fn restore_into(&self, state: &mut S, model: &mut M) {
        *state = self.state;
        *model = self.model.clone();
    }
}

/// How a standard spells the FMU-state names its messages use.
#[derive(Debug)]
pub struct StateNames {
    /// The handle type without its `fmiN` prefix (`FMUstate`, `FMUState`).
    pub handle: &'static str,
    /// The function that makes a state from the instance (`fmi2GetFMUstate`).
    pub get: &'static str,
    /// The function that makes a state from bytes (`fmi2DeSerializeFMUstate`).
    pub deserialize: &'static str,
}

/// The live FMU states of one instance, by handle: the address of the boxed state, unique
/// while it lives. Its errors are messages in the standard's spelling ([`StateNames`]).
#[derive(Debug)]
pub struct FmuStates<S, M> {
    names: &'static StateNames,
    live: HashMap<usize, Box<SavedState<S, M>>>,
}

impl<S, M> FmuStates<S, M> {
    /// No state yet; messages spelled as `names`.
    pub fn new(names: &'static StateNames) -> Self {
        FmuStates {
            names,
            live: HashMap::new(),
        }
    }

    /// Take ownership of a state and return its handle.
    pub fn register(&mut self, saved: SavedState<S, M>) -> usize {
        let boxed = Box::new(saved);
        let address = &*boxed as *const SavedState<S, M> as usize;
        self.live.insert(address, boxed);
        address
    }

    /// `fmi2GetFMUstate`/`fmi3GetFMUState`: `existing` = 0 registers `saved` as a new state, a
    /// live state is overwritten in place. Returns the handle; an `existing` that is neither 0
    /// nor live is an error.
    pub fn save(&mut self, existing: usize, saved: SavedState<S, M>) -> Result<usize, String> {
        if existing == 0 {
            return Ok(self.register(saved));
        }
        let slot = self.live.get_mut(&existing).ok_or_else(|| {
            format!(
                "*{} = {existing:#x} is neither NULL nor a live FMU state of this instance",
                self.names.handle
            )
        })?;
        **slot = saved;
        Ok(existing)
    }

    /// Deserialisation's rule: a live `existing` is overwritten, any other handle (NULL among
    /// them) makes a new state. Returns the handle.
    pub fn overwrite_or_register(&mut self, existing: usize, saved: SavedState<S, M>) -> usize {
        match self.live.get_mut(&existing) {
            Some(live) => {
                **live = saved;
                existing
            }
            None => self.register(saved),
        }
    }

    /// The live state `handle`; any other handle is an error.
    pub fn get(&self, handle: usize) -> Result<&SavedState<S, M>, String> {
        self.live.get(&handle).map(|b| &**b).ok_or_else(|| {
            let StateNames {
                handle: spelling,
                get,
                deserialize,
            } = self.names;
            format!(
                "{spelling} {handle:#x} is not a live FMU state of this instance (never returned \
                 by {get}/{deserialize}, or already freed)"
            )
        })
    }

    /// Release the state `handle` (nothing if it is not live).
    pub fn remove(&mut self, handle: usize) {
        self.live.remove(&handle);
    }

    /// How many states are live.
    pub fn len(&self) -> usize {
        self.live.len()
    }

    /// True if no state is live.
    pub fn is_empty(&self) -> bool {
        self.live.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn saved(state: u8, x: f64) -> SavedState<u8, Vec<f64>> {
        SavedState {
            state,
            model: vec![x],
        }
    }

    #[test]
    fn states_are_saved_overwritten_restored_and_released_by_handle() {
        static NAMES: StateNames = StateNames {
            handle: "FMUstate",
            get: "get",
            deserialize: "deserialize",
        };
        let mut states = FmuStates::new(&NAMES);
        let a = states.save(0, saved(1, 1.0)).unwrap();
        assert_ne!(a, 0, "a handle is an address, never NULL");
        // Overwritten in place: the same handle, the new contents.
        assert_eq!(states.save(a, saved(2, 2.0)), Ok(a));
        // A handle that is neither NULL nor live is refused.
        assert_eq!(
            states.save(a + 1, saved(3, 3.0)),
            Err(format!(
                "*FMUstate = {:#x} is neither NULL nor a live FMU state of this instance",
                a + 1
            ))
        );
        let b = states.overwrite_or_register(a + 1, saved(4, 4.0));
        assert_ne!(b, a);
        assert_eq!(states.len(), 2);
        let (mut state, mut model) = (0, Vec::new());
        states.get(a).unwrap().restore_into(&mut state, &mut model);
        assert_eq!((state, model), (2, vec![2.0]));
        states.remove(a);
        let gone = states.get(a).unwrap_err();
        assert!(
            gone.starts_with(&format!("FMUstate {a:#x} is not a live")),
            "{gone}"
        );
        assert!(gone.contains("never returned by get/deserialize"), "{gone}");
        assert_eq!(states.len(), 1);
    }
}

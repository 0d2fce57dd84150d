//! Which system drives a DOF, and the record of every switch.

use serde::Serialize;

/// The system driving one DOF (DESIGN.md, "Switching supervisor").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ActiveSystem {
    /// The undamped start-up system (eq. 7), indexed by the clock phase.
    Startup,
    /// The damped system (eq. 2) of the steady cycles, indexed by the canonical phase.
    Damped,
    /// The undamped transition system of the DOF's transition with this index
    /// (eq. 7), indexed by the canonical phase. The index is a `u16` (a DOF
    /// has at most [`MAX_TRANSITIONS`](crate::MAX_TRANSITIONS) transitions),
    /// so the type is 4 bytes and a reproduction's per-sample system columns
    /// a quarter of what a `usize` index would make them.
    Transition(u16),
    /// The damped system with the forcing term faded out and the goal moving to
    /// the final position.
    Ending,
}

/// One switch of one DOF from one system to another.
///
/// `y` and `v` are the state at the switch (carried unchanged), `a_before`
/// the acceleration the old system gives that state and `a_after` the new
/// one's; they agree to rounding (the goal offset makes them match).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Event {
    /// Time of the switch since the start (s).
    pub t: f64,
    /// Canonical phase after the switch, wrapped to `[0, 2 pi)` (rad).
    pub phase: f64,
    /// The DOF that switched.
    pub dof: usize,
    /// The system before.
    pub from: ActiveSystem,
    /// The system after.
    pub to: ActiveSystem,
    /// Position at the switch (demo units).
    pub y: f64,
    /// Velocity at the switch (units/s).
    pub v: f64,
    /// Acceleration of the old system at the switch state (units/s^2).
    pub a_before: f64,
    /// Acceleration of the new system at the switch state (units/s^2).
    pub a_after: f64,
}

/// A fixed-capacity event buffer: allocated once, never grows; events that do
/// not fit are counted instead.
#[derive(Debug)]
pub(crate) struct EventLog {
    events: Vec<Event>,
    dropped: usize,
}

/// A clone keeps the capacity (a derived clone of the `Vec` would not, and
/// the clone would drop every later event).
impl Clone for EventLog {
    fn clone(&self) -> Self {
        let mut events = Vec::with_capacity(self.events.capacity());
        events.extend_from_slice(&self.events);
        Self {
            events,
            dropped: self.dropped,
        }
    }
}

impl EventLog {
    /// An empty log for at most `capacity` events.
    pub(crate) fn with_capacity(capacity: usize) -> Self {
        Self {
            events: Vec::with_capacity(capacity),
            dropped: 0,
        }
    }

    /// Records `event`, or counts it as dropped when the buffer is full.
    pub(crate) fn push(&mut self, event: Event) {
        if self.events.len() < self.events.capacity() {
            self.events.push(event);
        } else {
            self.dropped = self.dropped.saturating_add(1);
        }
    }

    /// The recorded events, in order.
    pub(crate) fn events(&self) -> &[Event] {
        &self.events
    }

    /// Events that did not fit into the buffer.
    pub(crate) fn dropped(&self) -> usize {
        self.dropped
    }

    /// Switches so far, recorded or dropped.
    pub(crate) fn switches(&self) -> usize {
        self.events.len().saturating_add(self.dropped)
    }
}

#[cfg(test)]
mod tests {
    use super::ActiveSystem;

    /// A reproduction stores one `ActiveSystem` per DOF and sample: 4 bytes
    /// each, not the 16 a `usize` transition index would take.
    #[test]
    fn an_active_system_is_four_bytes() {
        assert_eq!(std::mem::size_of::<ActiveSystem>(), 4);
    }
}

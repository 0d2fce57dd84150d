//! Baseline and amplitude changes inside the demonstrations (paper Figs.
//! 6-7): a jump of more than a quarter amplitude between consecutive
//! extrema of one kind, found by [`cyclic_signal::Analysis::segments`], kept
//! only when every demonstration shows the same number of them, so the k-th
//! change of every demonstration is the same event of the task.

use cyclic_signal::Analysis;

use crate::prepare::SetAnalysis;

/// One change in one demonstration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DemoChange {
    /// Sample of the change.
    pub(crate) index: usize,
    /// The extremum before the change and the one after: the transition
    /// half-cycle.
    pub(crate) before: usize,
    pub(crate) after: usize,
    pub(crate) old_baseline: f64,
    pub(crate) new_baseline: f64,
    pub(crate) old_amplitude: f64,
    pub(crate) new_amplitude: f64,
}

/// Changes of DOF `d`, as `[k][m]` (change, demonstration); empty when the
/// demonstrations disagree on their number or show none.
pub(crate) fn consistent_changes(set: &SetAnalysis, d: usize) -> Vec<Vec<DemoChange>> {
    if set.demos.is_empty() {
        return Vec::new();
    }
    consistent_after_first(set, d, changes_of(set, d, 0))
}

/// [`consistent_changes`] of DOF `d` from the changes of the first
/// demonstration, `first` ([`changes_of`] demonstration 0): the other
/// demonstrations' changes are found only when it shows some, since
/// without any no number of changes is shared.
pub(crate) fn consistent_after_first(
    set: &SetAnalysis,
    d: usize,
    first: Vec<DemoChange>,
) -> Vec<Vec<DemoChange>> {
    if first.is_empty() {
        return Vec::new();
    }
    // One after another: a few microseconds each, less than waking a
    // pool thread for them.
    let mut per_demo = vec![first];
    per_demo.extend((1..set.demos.len()).map(|m| changes_of(set, d, m)));
    consistent(&per_demo)
}

/// The changes of DOF `d` in demonstration `m`, before the demonstrations
/// are compared ([`consistent`]).
pub(crate) fn changes_of(set: &SetAnalysis, d: usize, m: usize) -> Vec<DemoChange> {
    // A change needs one steady cycle before it: the amplitude ramp of
    // a start from rest is the start-up system's job, not a change.
    let demo = &set.demos[m];
    let onset = demo.phase.diagnostics.onset;
    let settled = set
        .moving_peaks_iter(m)
        .nth(1)
        .map_or(usize::MAX, |p| p.index);
    demo_changes(&demo.coordinates[d], settled.max(onset))
}

/// One DOF's changes per demonstration ([`changes_of`]) as `[k][m]`, or
/// none when the demonstrations disagree on their number.
pub(crate) fn consistent(per_demo: &[Vec<DemoChange>]) -> Vec<Vec<DemoChange>> {
    let k = per_demo.first().map_or(0, Vec::len);
    if k == 0 || per_demo.iter().any(|c| c.len() != k) {
        return Vec::new();
    }
    (0..k)
        .map(|i| per_demo.iter().map(|c| c[i]).collect())
        .collect()
}

fn demo_changes(a: &Analysis, onset: usize) -> Vec<DemoChange> {
    let Ok(segments) = a.segments() else {
        return Vec::new();
    };
    let mut extrema: Vec<usize> = a.peaks.iter().chain(&a.valleys).map(|e| e.index).collect();
    extrema.sort_unstable();
    segments
        .changes
        .iter()
        .filter(|c| c.index > onset)
        // A segment without a positive amplitude is not a cyclic segment.
        .filter(|c| c.old_amplitude > 0.0 && c.new_amplitude > 0.0)
        .filter_map(|c| {
            let before = extrema.iter().copied().filter(|&i| i < c.index).max()?;
            let after = extrema.iter().copied().find(|&i| i > c.index)?;
            Some(DemoChange {
                index: c.index,
                before,
                after,
                old_baseline: c.old_baseline,
                new_baseline: c.new_baseline,
                old_amplitude: c.old_amplitude,
                new_amplitude: c.new_amplitude,
            })
        })
        .collect()
}

/// Whether sample `j` lies in one of the transition half-cycles of `changes`
/// (for demonstration `m`).
pub(crate) fn in_transition(changes: &[Vec<DemoChange>], m: usize, j: usize) -> bool {
    changes.iter().any(|c| c[m].before <= j && j <= c[m].after)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Learner, LearnerConfig};

    fn analysed(set: &str) -> SetAnalysis {
        let demos = crate::prepare::tests::fixture_demos(set);
        assert!(demos.len() >= 2);
        Learner::new(LearnerConfig::default())
            .unwrap()
            .analyze(&demos)
            .unwrap()
    }

    /// Deciding from the first demonstration gives what comparing every
    /// demonstration's changes gives, on a set with changes and sets
    /// without.
    #[test]
    fn the_first_demonstration_decides_as_all_do() {
        let mut with_changes = 0;
        for name in ["synthetic/baseline_step", "painting", "synthetic/drifting"] {
            let set = analysed(name);
            for d in 0..set.names.len() {
                let all: Vec<Vec<DemoChange>> = (0..set.demos.len())
                    .map(|m| changes_of(&set, d, m))
                    .collect();
                let expected = consistent(&all);
                assert_eq!(consistent_changes(&set, d), expected, "{name} {d}");
                with_changes += usize::from(!expected.is_empty());
            }
        }
        assert!(with_changes > 0);
    }
}

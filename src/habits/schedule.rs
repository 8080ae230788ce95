//! The reference a learning thermostat gives a home: the occupant's own schedule. A change the
//! occupant made — a setting to one level — at about the same time of day on at least two
//! earlier days of the same kind (weekdays, or Saturdays and Sundays) is in the schedule, and
//! the schedule makes it again at that time of day, as a thermostat turns the manual changes it
//! sees repeated into its program. Only the occupant's changes count: what the robot set
//! itself is taken out before (a row's settings as the robot left them, [`View::left_as`]).
//!
//! The schedule used for a day is the one learned from the days before it, so it learns as the
//! log goes, like the thermostat, and is never told the change it is judged on. A log without
//! `local_time` has no time of day: its schedule is empty and never changes anything.

use chrono::{Datelike, NaiveDate, NaiveDateTime, Timelike, Weekday};

use super::state::{Dimension, View};
use crate::obslog::ObservationRecord;

/// How far apart two changes' times of day may be and still be the same time \[s\]: the
/// simulator's patrols come every 30 minutes.
pub const SAME_TIME_SECS: i64 = 1800;

const DAY_SECS: i64 = 86_400;

/// One change the occupant made, seen on a row at `date`, `secs` into that day.
#[derive(Debug, Clone, Copy)]
struct Change {
    date: NaiveDate,
    secs: i64,
    dim: usize,
    level: usize,
}

/// Every change the occupant made in a log, by kind of day, in order of their time of day.
pub struct Schedule {
    /// `[weekday changes, weekend changes]`.
    changes: [Vec<Change>; 2],
}

fn is_weekend(date: NaiveDate) -> bool {
    matches!(date.weekday(), Weekday::Sat | Weekday::Sun)
}

fn secs_of_day(time: NaiveDateTime) -> i64 {
    i64::from(time.num_seconds_from_midnight())
}

impl Schedule {
    /// The changes the occupant made to the settings of `dims` between each two consecutive
    /// rows of `records` (believed as `views`, one per row) that both have a local time, seen
    /// at the later row.
    pub fn from_log(dims: &[Dimension], views: &[Option<View>], records: &[ObservationRecord]) -> Self {
        let mut changes: [Vec<Change>; 2] = [Vec::new(), Vec::new()];
        for (h, pair) in views.windows(2).enumerate() {
            let (Some(before), Some(after)) = (&pair[0], &pair[1]) else { continue };
            let (Some(_), Some(seen)) = (records[h].local_time, records[h + 1].local_time) else { continue };
            for (dim, level) in before.occupant_changes(after, dims) {
                let change = Change { date: seen.date(), secs: secs_of_day(seen), dim, level };
                changes[usize::from(is_weekend(change.date))].push(change);
            }
        }
        for of_kind in &mut changes {
            of_kind.sort_by_key(|c| (c.secs, c.date, c.dim, c.level));
        }
        Self { changes }
    }

    /// The changes (dimension, level; sorted) the schedule learned from the days before `to`'s
    /// makes between the local times `from` and `to` to a home whose settings are `values`: of
    /// the repeated changes whose time of day falls in (from, to], for each setting the last.
    pub fn changes_between(&self, from: NaiveDateTime, to: NaiveDateTime, values: &[f64]) -> Vec<(usize, usize)> {
        let day = to.date();
        let of_kind = &self.changes[usize::from(is_weekend(day))];
        let start = secs_of_day(from);
        let span = if to - from >= chrono::TimeDelta::days(1) {
            DAY_SECS
        } else {
            (secs_of_day(to) - start).rem_euclid(DAY_SECS)
        };
        // For each setting, the last repeated change in the interval: (offset from `from`, level).
        let mut last: Vec<Option<(i64, usize)>> = vec![None; values.len()];
        // The changes whose time of day is in (start, start + span], around midnight too: one
        // or two runs of the list, sorted as it is by time of day.
        let after = |secs: i64| of_kind.partition_point(|c| c.secs <= secs);
        let end = start + span;
        let runs = if span >= DAY_SECS {
            [0..of_kind.len(), 0..0]
        } else if end < DAY_SECS {
            [after(start)..after(end), 0..0]
        } else {
            [after(start)..of_kind.len(), 0..after(end - DAY_SECS)]
        };
        for i in runs.into_iter().flatten() {
            let change = &of_kind[i];
            let offset = (change.secs - start).rem_euclid(DAY_SECS);
            let offset = if offset == 0 { DAY_SECS } else { offset };
            if change.date >= day || !repeated(of_kind, i, day) {
                continue;
            }
            let slot = &mut last[change.dim];
            if slot.is_none_or(|(at, level)| (offset, std::cmp::Reverse(change.level)) > (at, std::cmp::Reverse(level)))
            {
                *slot = Some((offset, change.level));
            }
        }
        last.iter()
            .enumerate()
            .filter_map(|(dim, slot)| slot.map(|(_, level)| (dim, level)))
            .filter(|&(dim, level)| values[dim] != level as f64)
            .collect()
    }
}

/// Whether change `i` of `of_kind` (sorted by time of day) was made again, to the same
/// level, within [`SAME_TIME_SECS`] of its time of day on another day before `day`.
fn repeated(of_kind: &[Change], i: usize, day: NaiveDate) -> bool {
    let this = of_kind[i];
    let near = |other: &Change| {
        let apart = (other.secs - this.secs).rem_euclid(DAY_SECS);
        apart.min(DAY_SECS - apart) <= SAME_TIME_SECS
    };
    let same = |other: &Change| {
        other.dim == this.dim && other.level == this.level && other.date != this.date && other.date < day
    };
    // Neighbours in time of day on both sides, around midnight too.
    let n = of_kind.len();
    (1..n).map(|step| &of_kind[(i + step) % n]).take_while(|o| near(o)).any(same)
        || (1..n).map(|step| &of_kind[(i + n - step) % n]).take_while(|o| near(o)).any(same)
}

//! When the occupant is home: away on weekdays during working hours, home in the evenings and at
//! weekends (with an optional weekend outing), each time shifted by a seeded random amount.

use chrono::{Datelike, NaiveDateTime, NaiveTime, TimeDelta, Weekday};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The occupant's week, in local clock times of the weather file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScheduleConfig {
    /// When they leave for work, Monday to Friday (`"08:00"`).
    pub weekday_leave: NaiveTime,
    /// When they come back, Monday to Friday.
    pub weekday_return: NaiveTime,
    /// A weekend afternoon out: leave and return times (default none: home all weekend).
    pub weekend_outing: Option<[NaiveTime; 2]>,
    /// Each leaving and returning time moves by a uniform draw in ± this \[min\].
    pub variation_min: f64,
}

impl Default for ScheduleConfig {
    fn default() -> Self {
        let at = |h, m| NaiveTime::from_hms_opt(h, m, 0).unwrap_or(NaiveTime::MIN);
        Self { weekday_leave: at(8, 0), weekday_return: at(18, 0), weekend_outing: None, variation_min: 30.0 }
    }
}

impl ScheduleConfig {
    /// The intervals \[s of sim time\] during which the occupant is home, for a run starting at
    /// local time `start` and lasting `duration_secs`, in order and not overlapping. Absences
    /// are drawn day by day from `rng`.
    pub fn home_intervals(&self, start: NaiveDateTime, duration_secs: f64, rng: &mut ChaCha8Rng) -> Vec<(f64, f64)> {
        let sim_secs = |t: NaiveDateTime| (t - start).as_seconds_f64();
        let variation_secs = self.variation_min.max(0.0) * 60.0;
        let mut jitter = |time: NaiveDateTime| {
            let shift = if variation_secs > 0.0 { rng.random_range(-variation_secs..=variation_secs) } else { 0.0 };
            sim_secs(time) + shift
        };
        // Absences day by day, from the day before the start (an absence may run into it).
        let mut away: Vec<(f64, f64)> = Vec::new();
        let mut day = start.date() - TimeDelta::days(1);
        while sim_secs(day.and_time(NaiveTime::MIN)) < duration_secs {
            let span = match day.weekday() {
                Weekday::Sat | Weekday::Sun => self.weekend_outing,
                _ => Some([self.weekday_leave, self.weekday_return]),
            };
            if let Some([leave, back]) = span {
                let (leave, back) = (jitter(day.and_time(leave)), jitter(day.and_time(back)));
                if back > leave {
                    away.push((leave, back));
                }
            }
            day += TimeDelta::days(1);
        }
        // Home is the rest of the run.
        let mut home = Vec::new();
        let mut from = 0.0;
        for (leave, back) in away {
            if leave > from && from < duration_secs {
                home.push((from, leave.min(duration_secs)));
            }
            from = from.max(back);
        }
        if from < duration_secs {
            home.push((from, duration_secs));
        }
        home
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Stream, rng_for};
    use chrono::NaiveDate;

    fn monday() -> NaiveDateTime {
        NaiveDate::from_ymd_opt(2013, 7, 8).unwrap().and_hms_opt(0, 0, 0).unwrap()
    }

    #[test]
    fn without_variation_the_week_is_the_clock_times() {
        let at = |h| NaiveTime::from_hms_opt(h, 0, 0).unwrap();
        let schedule =
            ScheduleConfig { variation_min: 0.0, weekend_outing: Some([at(14), at(17)]), ..ScheduleConfig::default() };
        let home = schedule.home_intervals(monday(), 7.0 * 86_400.0, &mut rng_for(1, Stream::Occupant));
        let h = 3600.0;
        // Mon–Fri: home until 08:00 and from 18:00; Sat and Sun: out 14:00–17:00.
        let mut expected = vec![(0.0, 8.0 * h)];
        for day in 0..4 {
            let d = f64::from(day) * 24.0 * h;
            expected.push((d + 18.0 * h, d + 32.0 * h));
        }
        expected.push((4.0 * 24.0 * h + 18.0 * h, 5.0 * 24.0 * h + 14.0 * h));
        expected.push((5.0 * 24.0 * h + 17.0 * h, 6.0 * 24.0 * h + 14.0 * h));
        expected.push((6.0 * 24.0 * h + 17.0 * h, 7.0 * 24.0 * h));
        assert_eq!(home, expected);
    }

    #[test]
    fn variation_stays_within_its_bound_and_follows_the_seed() {
        let schedule = ScheduleConfig::default();
        let draw = |seed| schedule.home_intervals(monday(), 3.0 * 86_400.0, &mut rng_for(seed, Stream::Occupant));
        let home = draw(5);
        assert_eq!(home, draw(5));
        assert_ne!(home, draw(6));
        // Monday's departure: 08:00 ± 30 min; Monday's return: 18:00 ± 30 min.
        assert!((home[0].1 - 8.0 * 3600.0).abs() <= 1800.0);
        assert!((home[1].0 - 18.0 * 3600.0).abs() <= 1800.0);
        assert!(home.windows(2).all(|w| w[0].1 < w[1].0), "{home:?}");
    }

    #[test]
    fn clock_times_read_as_hours_and_minutes() {
        let schedule: ScheduleConfig =
            toml::from_str("weekday_leave = \"07:45\"\nweekend_outing = [\"13:30\", \"16:00\"]").unwrap();
        assert_eq!(schedule.weekday_leave, NaiveTime::from_hms_opt(7, 45, 0).unwrap());
        assert_eq!(schedule.weekend_outing.unwrap()[0], NaiveTime::from_hms_opt(13, 30, 0).unwrap());
        assert_eq!(schedule.weekday_return, ScheduleConfig::default().weekday_return);
    }
}

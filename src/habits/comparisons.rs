//! The comparisons of the max-margin problem, built from the kept samples: the feature
//! expectations of what the occupant chose against each alternative.

use super::footprints::Sample;
use super::irl::Posed;
use super::learn::LearnConfig;
use super::model::IrlHabit;

/// The comparisons of the max-margin problem: at each kept sample's cue, the settings the
/// occupant chose against each setting of one cluster changed to another level — the paper's
/// α1 (agreeable with the habit) against α2 (the disagreeable alternatives). Identical
/// comparisons constrain ω identically and are posed once — weighing, with `count_repeats`, as
/// many as the samples that posed them. With `weak_agreeable`, only a setting the occupant
/// changed is held to the margin; the settings they left as they were are held weakly (not
/// worse than the alternative).
pub fn comparisons(model: &IrlHabit, kept: &[&Sample], config: &LearnConfig) -> (Vec<Vec<f64>>, Vec<Posed>) {
    use std::collections::HashMap;
    type Map<K, V> = HashMap<K, V, foldhash::fast::FixedState>;
    // A comparison by what poses it: the cue bins, the settings chosen, the setting changed,
    // its other level and whether it is held to the margin.
    type Asked = (Vec<usize>, Vec<usize>, usize, usize, bool);
    let mut diffs: Vec<Vec<f64>> = Vec::new();
    let mut posed: Vec<Posed> = Vec::new();
    // Comparisons posed so far by a hash of their values' bits (and how each is held), each
    // hash with the comparisons that have it; equal only if every bit is. Keyed by the bits
    // themselves this map held a second copy of every comparison (a year's learn: 168 MB a
    // cue choice).
    let mut seen: Map<(u64, bool), Vec<usize>> = Map::default();
    let bits_hash = |diff: &[f64]| {
        use std::hash::{BuildHasher, Hasher};
        let mut hasher = foldhash::fast::FixedState::default().build_hasher();
        diff.iter().for_each(|v| hasher.write_u64(v.to_bits()));
        hasher.finish()
    };
    let same_bits = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    // Samples at one cue bin with one choice pose the same comparisons: each (cue bins,
    // settings) is rolled out once, and each comparison it poses is found again by that key
    // rather than by its values.
    let mut expectations: Map<(Vec<usize>, Vec<usize>), Vec<f64>> = Map::default();
    let mut posed_by: Map<Asked, usize> = Map::default();
    let mut mu_of = |bins: &[usize], levels: &[usize]| -> Vec<f64> {
        expectations
            .entry((bins.to_vec(), levels.to_vec()))
            .or_insert_with(|| model.basis.expectations(&model.transitions, &model.discount, bins, levels))
            .clone()
    };
    for sample in kept {
        let bins = model.abstraction.cue_bins(&sample.cue);
        let chosen = model.abstraction.setting_levels(&sample.chosen());
        let met = model.abstraction.setting_levels(&sample.cue);
        let mut mu = None;
        for s in 0..chosen.len() {
            for l in (0..model.basis.levels[s]).filter(|&l| l != chosen[s]) {
                let margin = !config.weak_agreeable || chosen[s] != met[s];
                let key = (bins.clone(), chosen.clone(), s, l, margin);
                let k = match posed_by.get(&key) {
                    Some(&k) => Some(k),
                    None => {
                        let mu = mu.get_or_insert_with(|| mu_of(&bins, &chosen));
                        let mut other = chosen.clone();
                        other[s] = l;
                        let alt = mu_of(&bins, &other);
                        let diff: Vec<f64> = mu.iter().zip(&alt).map(|(a, b)| a - b).collect();
                        let hashed = (bits_hash(&diff), margin);
                        let found =
                            seen.get(&hashed).and_then(|ks| ks.iter().copied().find(|&k| same_bits(&diffs[k], &diff)));
                        posed_by.insert(key, found.unwrap_or(diffs.len()));
                        if found.is_none() {
                            seen.entry(hashed).or_default().push(diffs.len());
                            diffs.push(diff);
                            posed.push(Posed { weight: 1.0, margin });
                        }
                        found
                    }
                };
                if let (Some(k), true) = (k, config.count_repeats) {
                    posed[k].weight += 1.0;
                }
            }
        }
    }
    (diffs, posed)
}

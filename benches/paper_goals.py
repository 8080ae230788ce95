#!/usr/bin/env python3
"""Issue 30's goals, measured on an experiment's output folder (`habitbot experiment ... --out OUT`):
IRL after 7 days, per split, the mean r_A and r_D over the seeds of each seed's mean over the
habit × object sets (r_D over the sets where the seed has decision points), with the 95 %
interval (Student's t); in how many of the sets IRL's r_D is at or below the decision tree's and
clearly below it (the intervals apart); evening_at_home's r_D; the mean balanced accuracy over
the sets; and how many of IRL's curves (r_A, r_D, balanced accuracy of each set) fall by more
than their interval from day 3 to day 7. Usage: python3 benches/paper_goals.py OUT
"""
import csv, sys, math, collections
res = list(csv.DictReader(open(sys.argv[1] + '/results.csv')))
summ = list(csv.DictReader(open(sys.argv[1] + '/summary.csv')))
# Student's t at 97.5 % for n − 1 degrees of freedom (19: 20 seeds).
T = {19: 2.093, 18: 2.101, 17: 2.110, 16: 2.120, 15: 2.131, 9: 2.262, 5: 2.571, 3: 3.182}
def ci(xs):
    n = len(xs); m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    return m, T.get(n - 1, 2.09) * sd / math.sqrt(n)
for split in ['same_weather', 'new_cues']:
    per_seed_a = collections.defaultdict(list); per_seed_d = collections.defaultdict(list)
    for r in res:
        if r['method'] == 'irl' and r['split'] == split and r['days'] == '7':
            per_seed_a[r['seed']].append(float(r['r_a']))
            if int(r['decision_points']) > 0:
                per_seed_d[r['seed']].append(float(r['r_d']))
    a = ci([sum(v) / len(v) for v in per_seed_a.values()])
    d = ci([sum(v) / len(v) for v in per_seed_d.values() if v])
    print(f"{split}: r_A {a[0]:.3f} ± {a[1]:.3f}, r_D {d[0]:.3f} ± {d[1]:.3f}")
    # vs tree per set
    sets = sorted({(r['habit'], r['objects']) for r in summ})
    at_or_below = clearly = 0
    for h, o in sets:
        g = {r['method']: r for r in summ if r['habit'] == h and r['objects'] == o and r['split'] == split and r['days'] == '7'}
        i, t = g['irl'], g['decision-tree']
        ri, ci_i, rt, ci_t = float(i['r_d']), float(i['r_d_ci95']), float(t['r_d']), float(t['r_d_ci95'])
        at_or_below += ri <= rt; clearly += ri + ci_i < rt - ci_t
    print(f"   r_D at or below the tree in {at_or_below} of 8 sets, clearly below in {clearly}")
    ev = [r for r in summ if r['method'] == 'irl' and r['split'] == split and r['days'] == '7' and r['habit'] == 'evening_at_home']
    print('   evening_at_home r_D', [round(float(r['r_d']), 3) for r in ev], 'balanced', round(sum(float(r['balanced_a']) for r in summ if r['method']=='irl' and r['split']==split and r['days']=='7')/8, 3))
    falls = 0
    for h, o in sets:
        g = {r['days']: r for r in summ if r['method'] == 'irl' and r['habit'] == h and r['objects'] == o and r['split'] == split}
        for k, better in [('r_a', 1), ('r_d', -1), ('balanced_a', 1)]:
            d3, d7 = g['3'], g['7']
            drop = better * (float(d3[k]) - float(d7[k]))
            if drop > max(float(d3[k + '_ci95']), float(d7[k + '_ci95'])):
                falls += 1
    print(f"   curves (r_A, r_D, balanced × 8 sets) falling by more than their interval from day 3 to 7: {falls}")

#!/usr/bin/python3
# TEMPORARY (sheetmass diagnostic): tools/sheet_area_detail.py DIAG.csv SUMMARY.json [T0:T1 ...]
"""Cumulate the sheet diagnostic CSV into mechanism x window, % of A0."""
import sys, csv, json
diag, summ = sys.argv[1], sys.argv[2]
A0 = json.load(open(summ))['metrics']['fluid_area_initial'] if 'metrics' in json.load(open(summ)) else json.load(open(summ))['fluid_area_initial']
rows = list(csv.DictReader(open(diag)))
wins = [(0, 2e-3), (2e-3, 4e-3), (4e-3, 7.01e-3)]
if len(sys.argv) > 3: wins = [tuple(map(float, w.split(':'))) for w in sys.argv[3:]]
R = ['tip', 'imp', 'sheet']
def f(r, k): return float(r[k])
mech = {}
def add(name, fn):
    mech[name] = fn
add('total remesh (new - prev)', lambda r: f(r,'new') - f(r,'prev'))
add('solver', lambda r: f(r,'solver'))
add('alpha / retriangulation (T0 - prev)', lambda r: f(r,'t0') - f(r,'prev'))
for reg in R:
    add(f'  alpha, faces with a wall vertex, {reg}', lambda r, reg=reg: f(r,'alphaW_'+reg))
    add(f'  alpha, fluid-only faces, {reg}', lambda r, reg=reg: f(r,'alphaF_'+reg))
add('add/remove (new - T0)', lambda r: f(r,'new') - f(r,'t0'))
for reg in R:
    add(f'  add/remove, wall-vertex faces, {reg}', lambda r, reg=reg: f(r,'addremW_'+reg))
    add(f'  add/remove, fluid-only faces, {reg}', lambda r, reg=reg: f(r,'addremF_'+reg))
add('  est. close-pair removals, troughs (+)', lambda r: sum(f(r,'closeP_'+g) for g in R))
add('  est. close-pair removals, crests (-)', lambda r: sum(f(r,'closeN_'+g) for g in R))
for reg in R:
    add(f'    close-pair net, {reg}', lambda r, reg=reg: f(r,'closeP_'+reg) + f(r,'closeN_'+reg))
add('  est. wall-distance removals (+)', lambda r: sum(f(r,'wallP_'+g) for g in R))
add('  est. wall-distance removals (-)', lambda r: sum(f(r,'wallN_'+g) for g in R))
add('  dropped outside (nodal area)', lambda r: -sum(f(r,'drop_'+g) for g in R))
cnt = {'n_close': 0, 'n_wall': 0, 'n_complex': 0, 'n_added': 0}
print('| mechanism | ' + ' | '.join(f'{a*1e3:g}-{b*1e3:g} ms' for a, b in wins) + ' | all |')
print('|---|' + '---|' * (len(wins) + 1))
for name, fn in mech.items():
    vals = []
    for a, b in wins:
        vals.append(sum(fn(r) for r in rows if a < f(r,'t') <= b) / A0 * 100)
    tot = sum(fn(r) for r in rows) / A0 * 100
    print(f'| {name} | ' + ' | '.join(f'{v:+.2f}' for v in vals) + f' | {tot:+.2f} |')
for k in cnt:
    vals = [sum(f(r,k) for r in rows if a < f(r,'t') <= b) for a, b in wins]
    print(f'| count {k} | ' + ' | '.join(f'{v:.0f}' for v in vals) + f' | {sum(vals):.0f} |')
print()
print('| alpha share by geometry | ' + ' | '.join(f'{a*1e3:g}-{b*1e3:g} ms' for a, b in wins) + ' | all |')
print('|---|' + '---|' * (len(wins) + 1))
for key, label in [('creC', 'created outside prev domain, contact faces (3 exposed)'), ('creP', 'created outside prev domain, other faces'),
                   ('desR', 'lost: prev face alpha-rejected'), ('desF', 'lost: prev face not Delaunay (flipped), area not covered')]:
    for reg in R:
        vals = [sum(f(r, key+'_'+reg) for r in rows if a < f(r,'t') <= b) / A0 * 100 for a, b in wins]
        print(f'| {label}, {reg} | ' + ' | '.join(f'{v:+.2f}' for v in vals) + f' | {sum(vals):+.2f} |')
vals = [sum(sum(f(r, k+'_'+g) for k in ['creC','creP','desR','desF'] for g in R) for r in rows if a < f(r,'t') <= b) / A0 * 100 for a, b in wins]
print('| sum (check against alpha share) | ' + ' | '.join(f'{v:+.2f}' for v in vals) + f' | {sum(vals):+.2f} |')
print()
for k in ['creCw0','creCw1','creCw2','desw0','desw1','desw2']:
    vals = [sum(f(r, k) for r in rows if a < f(r,'t') <= b) / A0 * 100 for a, b in wins]
    n = k.replace('creCw','creCn').replace('desw','desn')
    cnts = [sum(f(r, n) for r in rows if a < f(r,'t') <= b) for a, b in wins]
    print(f'| sheet {k} (faces with N wall vertices) | ' + ' | '.join(f'{v:+.2f} ({c:.0f})' for v, c in zip(vals, cnts)) + f' | {sum(vals):+.2f} ({sum(cnts):.0f}) |')

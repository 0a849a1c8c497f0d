#!/usr/bin/python3
# TEMPORARY (sheetmass diagnostic): tools/sheet_area_table.py R5_DIAG.csv R5_SUMMARY.json R10_DIAG.csv R10_SUMMARY.json
# DIAG.csv written by fluid_pfem with PFSI_SHEETDIAG=DIAG.csv (this commit only); see docs/fluid-remeshing.md.
import sys, csv, json
def load(diag, summ):
    m = json.load(open(summ)); m = m.get('metrics', m)
    return list(csv.DictReader(open(diag))), m['fluid_area_initial']
wins = [(0, 2e-3), (2e-3, 4e-3), (4e-3, 7.01e-3)]
R = ['tip', 'imp', 'sheet']
def f(r, k): return float(r[k])
M = [
 ('remeshing, total (`area_change_remesh`)', lambda r: f(r,'new') - f(r,'prev')),
 ('solver', lambda r: f(r,'solver')),
 ('**α test / re-triangulation** (same nodes: T0 − previous mesh)', lambda r: f(r,'t0') - f(r,'prev')),
 ('&nbsp; contacts made (3 exposed nodes), sheet', lambda r: f(r,'creC_sheet')),
 ('&nbsp; contacts made, tip', lambda r: f(r,'creC_tip')),
 ('&nbsp; contacts made, impact zone', lambda r: f(r,'creC_imp')),
 ('&nbsp; other new faces outside the previous domain', lambda r: sum(f(r,'creP_'+g) for g in R)),
 ('&nbsp; previous faces α-rejected, sheet', lambda r: f(r,'desR_sheet')),
 ('&nbsp; previous faces α-rejected, tip + impact', lambda r: f(r,'desR_tip') + f(r,'desR_imp')),
 ('&nbsp; previous faces flipped away, area not re-covered, sheet', lambda r: f(r,'desF_sheet')),
 ('&nbsp; the same, tip + impact', lambda r: f(r,'desF_tip') + f(r,'desF_imp')),
 ('&nbsp; (sampling residual)', lambda r: f(r,'t0') - f(r,'prev') - sum(f(r, k+'_'+g) for k in ['creC','creP','desR','desF'] for g in R)),
 ('**addition/removal** (final − T0)', lambda r: f(r,'new') - f(r,'t0')),
 ('&nbsp; close-pair removals, estimate: troughs / crests', None),
 ('&nbsp; wall-distance removals, estimate', lambda r: sum(f(r,'wallP_'+g) + f(r,'wallN_'+g) for g in R)),
 ('sheet contacts (f, w, w): made / lost (events)', None),
]
runs = [load(sys.argv[i], sys.argv[i+1]) for i in (1, 3)]
print('| mechanism | ' + ' | '.join(f'R/{n} {a*1e3:g}–{min(b,7e-3)*1e3:g} ms' for n in (5, 10) for a, b in wins) + ' | R/5 all | R/10 all |')
print('|---|' + '---|' * 8)
for name, fn in M:
    cells = []
    for rows, A0 in runs:
        ws = wins + [(0, 1)]
        for a, b in ws:
            sel = [r for r in rows if a < f(r,'t') <= b]
            if name.startswith('&nbsp; close-pair'):
                p = sum(f(r,'closeP_'+g) for r in sel for g in R) / A0 * 100
                n = sum(f(r,'closeN_'+g) for r in sel for g in R) / A0 * 100
                cells.append(f'{p:+.1f} / {n:+.1f}')
            elif name.startswith('sheet contacts'):
                c = sum(f(r,'creCw2') for r in sel) / A0 * 100
                l = sum(f(r,'desw2') for r in sel) / A0 * 100
                nc = sum(f(r,'creCn2') for r in sel); nl = sum(f(r,'desn2') for r in sel)
                cells.append(f'{c:+.1f} / {l:+.1f} ({nc:.0f} / {nl:.0f})')
            else:
                cells.append(f'{sum(fn(r) for r in sel) / A0 * 100:+.2f}')
    # reorder: R/5 windows, R/10 windows, R/5 all, R/10 all
    c5, c10 = cells[:4], cells[4:]
    print(f'| {name} | ' + ' | '.join(c5[:3] + c10[:3] + [c5[3], c10[3]]) + ' |')

# Fills docs/results.md's and README.md's pending blocks for one dataset from its run folder.
# usage: fill_results.py sun360|modelnet RUN_DIR LOG [--dry]
# LOG is the run's printed output (the table goes to stdout); WT names another checkout.
import sys, re, pathlib, shutil, subprocess, json
ds, run, log = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
dry = '--dry' in sys.argv
import os
root = pathlib.Path(os.environ.get('WT', pathlib.Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent)); import pngz

# 1. the printed results table (exact digits), cross-checked against results.json
lines = log.read_text(errors='replace').split('\n')
starts = [i for i, l in enumerate(lines) if l.startswith('| method | average | ± | adversarial')]
assert starts, 'no results table in the log'
i = starts[-1]; table = []
while i < len(lines) and lines[i].startswith('|'):
    table.append(lines[i]); i += 1
rows = {}
for l in table[2:]:
    c = [x.strip() for x in l.strip('|').split('|')]
    rows[c[0]] = c
js = json.loads((run / 'results.json').read_text())['methods']
for name, c in rows.items():
    m = js[name]
    for k, col in (('average', 1), ('adversarial', 3)):
        assert abs(float(c[col]) - m[k]) < 0.0051, (name, k, c[col], m[k])
transfer = (run / 'transfer.md').read_text().strip()

# The commit the run was built from (its run.json), named in every seed-1 heading.
commit = json.loads((run / 'run.json').read_text())['commit']
assert commit != 'unknown' and not commit.endswith('-dirty'), f'run built from {commit}: not a clean commit'
date = subprocess.run(['git', '-C', str(root), 'log', '-1', '--format=%cs', commit],
                      capture_output=True, text=True, check=True).stdout.strip()
stamp = f'{commit[:7]} ({date})'
# Every flag at its default but possibly --threads (results do not depend on the thread count).
record = json.loads((run / 'run.json').read_text())
args = record['command'].split()[1:]
i = 0; other = []
while i < len(args):
    if args[i] in ('--threads', '--out'): i += 2; continue
    other.append(args[i]); i += 1
assert not other, f'the run was made with flags other than --threads and --out: {other}'
threads_flag = f" --threads {record['threads']}" if '--threads' in args else ''
flags_note = ('otherwise default flags; results do not depend on the thread count'
              if threads_flag else 'default flags')

def block(text, key, body):
    a, b = f'<!-- PENDING:{key} -->', f'<!-- /PENDING:{key} -->'
    i, j = text.index(a), text.index(b) + len(b)
    return text[:i] + body.strip('\n') + text[j:]

name = {'sun360': 'scenes', 'modelnet': 'objects'}[ds]
res = (root / 'docs/results.md').read_text()
res = block(res, f'{ds}-results',
            f"`lookaround_{ds}{threads_flag}` ({flags_note}), as the run printed it (errors ×1000; "
            "`results.json` holds the same to six digits):\n\n" + '\n'.join(table))
res = block(res, f'{ds}-transfer', f"`transfer.md` of the same run:\n\n{transfer}")

# 2. pictures: recompressed losslessly into docs/results/
out = root / 'docs/results'; out.mkdir(exist_ok=True)
pics = [('error_vs_glimpse.png', 'Fig. 3a: error after each glimpse, every method', 480),
        ('episode_0.png', 'Fig. 4: one test episode (truth, then the prediction after each glimpse)', 480),
        ('convergence.png', 'Fig. S3: validation error per epoch of every phase-2 method', 480),
        ('sidekick_reward_map.png', "Fig. S1: the reward sidekick's view scores", 360),
        ('sidekick_coverage.png', "Fig. S1: the demonstration sidekick's coverage", 360)]
md = []
for f, cap, w in pics:
    src = run / f
    if not src.exists():
        md.append(f'- {cap}: not written by this run'); continue
    dst = out / f'{ds}_{f}'
    if not dry: pngz.recompress(src, dst)
    md.append(f'{cap} (`{f}`):\n\n<img src="results/{ds}_{f}" width="{w}">\n')
res = block(res, f'{ds}-pictures', '\n'.join(md))

# 2b. behaviour: the all-starts table of behaviour.md and behaviour.png
beh = (run / 'behaviour.md').read_text().split('\n')
k = beh.index('## All start elevations') + 1
while not beh[k].startswith('|'): k += 1
btable = []
while k < len(beh) and beh[k].startswith('|'):
    btable.append(beh[k]); k += 1
if not dry: pngz.recompress(run / 'behaviour.png', out / f'{ds}_behaviour.png')
res = block(res, f'{ds}-behaviour',
            f"`behaviour.md` of the same run (all start elevations):\n\n" + '\n'.join(btable) +
            f'\n\nWhere the glimpses land (`behaviour.png`):\n\n<img src="results/{ds}_behaviour.png" width="640">\n')

# 3. README: the seed-1 column
readme = (root / 'README.md').read_text()
a, b = f'<!-- PENDING:readme-{ds} -->', f'<!-- /PENDING:readme-{ds} -->'
i, j = readme.index(a), readme.index(b) + len(b)
body = readme[i + len(a):j - len(b)].strip('\n').split('\n')
new = []
for l in body:
    c = l.strip('|').split('|')
    m = c[0].strip()
    if m in rows:
        c[1] = f' {rows[m][1]} / {rows[m][3]} '
    new.append('|' + '|'.join(c) + '|')
readme = readme[:i] + '\n'.join(new) + readme[j:]
if ds == 'sun360':
    readme = readme.replace('those of the sun360 default run at c53ebcc (2026-12-17, the 12-epoch recipe of then):',
                            'those of the sun360 default run at 4dc6219 (2026-12-22):')
    readme = readme.replace('<img src="docs/episode_sun360.png" width="300"> <img src="docs/convergence_sun360.png" width="480">',
                            '<img src="docs/results/sun360_episode_0.png" width="300"> <img src="docs/results/sun360_convergence.png" width="480">')
res = res.replace('4dc6219 (2026-12-22)', stamp).replace('at 4dc6219 (default flags)', f'at {commit[:7]} (default flags)')
readme = readme.replace('4dc6219 (2026-12-22)', stamp)
readme = readme.replace('the seed-1 column, run at\none stated commit, is still to be filled in (–)', f'the seed-1 column at {stamp}')
if dry:
    print('\n'.join(table)); print(transfer); print('\n'.join(btable)); print('\n'.join(new))
else:
    (root / 'docs/results.md').write_text(res); (root / 'README.md').write_text(readme)
    print('filled', ds)

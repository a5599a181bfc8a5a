#!/bin/sh
# draw.sh -- 'mrb draw' and the ParaView series, checked by their contents:
#   - the reference prism: the drawn edges are the parallelepiped's 12
#     edges between its 8 corners, computed here from the model's numbers;
#     each mount's triad points along its P, Q, R axes (a 15 deg tilt about
#     y: R = (+-sin 15, 0, cos 15)) with lengths in the ratio of the
#     stiffnesses; the force arrow ends at its corner; the ground marks are
#     the four bottom corners;
#   - the engine's modes: each figure's title gives the frequency and the
#     dominant coordinate that 'mrb modal' writes; a displaced body keeps
#     every edge's length (it is turned rigidly); its centre of mass moves
#     by the stated scale times the mass-normalised shape; the animation
#     has 24 frames, its quarter-period frame the still's shape and its
#     first the rest;
#   - ParaView: every .vtu and .pvd parses as XML; the displacement of each
#     corner of the prism at an output time is u + theta x r from
#     transient.csv; a mode's field 'frequency' is the modal frequency;
#     meshio (python3-meshio), a reader other than mrb's, loads the files;
#   - a title with quotes and a system() call stays text; the options.
# Skipped (77) without NumPy.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
PY=/usr/bin/python3
. "$top_srcdir/tests/lib.sh"
havepy=1
if ! [ -x "$PY" ] || ! "$PY" -c 'import numpy' 2>/dev/null; then
    echo "draw.sh: NumPy is not installed (apt-get install python3-numpy): the contents are not checked"
    havepy=0
fi

expect 0 "draw the prism" -- "$MRB" -q draw "$top_srcdir/models/prism.mrb" -o "$tmp/prism"
expect 0 "draw the engine's modes" -- "$MRB" -q draw --modes "$top_srcdir/models/engine.mrb" -o "$tmp/engine"
expect 0 "the engine's modes by mrb modal" -- "$MRB" -q modal "$top_srcdir/models/engine.mrb" -o "$tmp/emodal"
# a second transient with the ParaView series: transient_2.pvd
{ cat "$top_srcdir/models/prism.mrb"
  echo 'analysis transient { end 40 ms; step 1 ms; initial static; output vtk }'; } > "$tmp/prism2.mrb"
expect 0 "a transient with output vtk" -- "$MRB" -q run "$tmp/prism2.mrb" -o "$tmp/p2"
for f in model.png model.svg model.vtu draw.gp; do
    [ -s "$tmp/prism/$f" ] && ok || bad "mrb draw wrote no $f"
done
for k in 1 2 3 4 5 6; do
    for f in "mode_$k.png" "mode_$k.gif" "modes_vtk/modes_00000$((k - 1)).vtu"; do
        [ -s "$tmp/engine/$f" ] && ok || bad "mrb draw --modes wrote no $f"
    done
done
[ -e "$tmp/engine/mode_7.png" ] && bad "a seventh mode of a six-DOF model" || ok

# a small knob that turns much in its mode; a left-handed parallelepiped; bodies given by inertia
cat > "$tmp/rot.mrb" <<'EOM'
body frame { shape box(4, 1, 0.2); density 7850 kg/m^3 }
body knob { shape box(50 mm, 50 mm, 50 mm); density 1000 kg/m^3; at (2, 0.5, 0.3) }
body left { shape parallelepiped((0.3, 0, 0), (0, 0, 0.2), (0, 0.2, 0)); density 1000 kg/m^3; at (3, 0.5, 0.6) }
mount f1 { connect ground to frame at frame.corner(0, 0, 0); stiffness (1e6, 1e6, 1e6) }
mount f2 { connect ground to frame at frame.corner(1, 0, 0); stiffness (1e6, 1e6, 1e6) }
mount f3 { connect ground to frame at frame.corner(1, 1, 0); stiffness (1e6, 1e6, 1e6) }
mount f4 { connect ground to frame at frame.corner(0, 1, 0); stiffness (1e6, 1e6, 1e6) }
mount k { connect frame to knob at knob.bottom; stiffness (1e5, 1e5, 1e5); rotational stiffness (1, 1, 1) }
mount l { connect frame to left at left.center; stiffness (1e5, 1e5, 1e5); rotational stiffness (1e3, 1e3, 1e3) }
EOM
expect 0 "draw a knob that turns" -- "$MRB" -q --no-plot draw --modes=8 "$tmp/rot.mrb" -o "$tmp/rot"
for mdl in freefree halfcar; do
    expect 0 "draw $mdl" -- "$MRB" -q --no-plot draw "$top_srcdir/models/$mdl.mrb" -o "$tmp/$mdl"
done

# the hostile title (below) is drawn first: the checks read its script
cat > "$tmp/hostile.mrb" <<'EOF'
title "it's'; system('touch PWNED'); print '\" `touch PWNED2`"
body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }
mount m { connect ground to b at (0, 0, 0); stiffness (1e4, 1e4, 1e4) }
EOF
expect 0 "draw a hostile title" -- "$MRB" -q draw --modes=2 "$tmp/hostile.mrb" -o "$tmp/h"
ls "$tmp/h"/PWNED* "$tmp"/PWNED* >/dev/null 2>&1 && bad "the title ran a command" || ok
[ -s "$tmp/h/model.png" ] && [ -s "$tmp/h/mode_2.gif" ] && ok || bad "the hostile model's figures"

# bodies that a view shows at one place are named one under another: the
# knob stands over the frame's middle, so from the top their centres meet
same=$(awk '/^unset label/ { v++ }
            /^set label .*#222222/ { s = $0; sub(/^.* at /, "", s); sub(/ font.*/, "", s); print v ": " s }' \
       "$tmp/rot/draw.gp" | sort | uniq -d)
[ -z "$same" ] && grep -q "'knob' at .* offset 0.8, -0.4 " "$tmp/rot/draw.gp" && ok ||
    bad "two bodies' names drawn at one place: $same"

if [ "$havepy" = 1 ]; then "$PY" - "$tmp" <<'EOP' && ok || bad "the pictures' and the ParaView files' contents"; fi
import sys, re, math, csv, glob, os
import xml.etree.ElementTree as ET
import numpy as np
tmp = sys.argv[1]
fails = []
def check(cond, what):
    if not cond:
        fails.append(what)

def blocks(path):
    s = open(path).read()
    return s, {m.group(1): m.group(2) for m in re.finditer(r'^\$(\w+) << EOD\n(.*?)^EOD$', s, re.M | re.S)}

def rows(text):
    return [list(map(float, l.split()[:6])) for l in text.split('\n') if l.strip()]

def segments(text):
    out = []
    for chunk in re.split(r'\n\s*\n', text.strip()):
        pts = [list(map(float, l.split())) for l in chunk.split('\n') if l.strip()]
        if pts:
            out.append(np.array(pts))
    return out

# --- the prism: corners from the model's numbers (mm) ---
s, B = blocks(tmp + '/prism/draw.gp')
a, b, h, phi = 600.0, 400.0, 250.0, math.radians(75)
e = [np.array([a, 0, 0]), np.array([b * math.cos(phi), b * math.sin(phi), 0]), np.array([0, 0, h])]
corner = {(u, v, w): u * e[0] + v * e[1] + w * e[2] for u in (0, 1) for v in (0, 1) for w in (0, 1)}
segs = segments(B['BODY'])
check(len(segs) == 12, 'the prism has %d edges, not 12' % len(segs))
def which(p):
    for k, c in corner.items():
        if np.linalg.norm(p - c) < 1e-3:
            return k
    return None
edges = set()
for sg in segs:
    k0, k1 = which(sg[0]), which(sg[-1])
    check(k0 is not None and k1 is not None, 'an edge end %s is no corner' % sg[0])
    if k0 and k1:
        check(sum(x != y for x, y in zip(k0, k1)) == 1, 'edge %s-%s is not an edge of the solid' % (k0, k1))
        edges.add(frozenset((k0, k1)))
check(len(edges) == 12, 'the 12 edges are not all different')
com = rows(B['COM'])[0]
check(np.allclose(com[:3], (e[0] + e[1] + e[2]) / 2, atol=1e-3), 'centre of mass %s' % com)
t = math.radians(15)
sign = [1, -1, -1, 1]                 # m1 and m4 lean one way, m2 and m3 the other
at = [corner[(0, 0, 0)], corner[(1, 0, 0)], corner[(1, 1, 0)], corner[(0, 1, 0)]]
P, Q, R = (np.array(rows(B[x])) for x in 'PQR')
for i in range(4):
    st = sign[i] * t
    want = {'P': np.array([math.cos(st), 0, -math.sin(st)]), 'Q': np.array([0, 1, 0]),
            'R': np.array([math.sin(st), 0, math.cos(st)])}
    for name, T in (('P', P), ('Q', Q), ('R', R)):
        check(np.allclose(T[i, :3], at[i], atol=1e-3), 'triad %s of m%d starts at %s' % (name, i + 1, T[i, :3]))
        d = T[i, 3:6] / np.linalg.norm(T[i, 3:6])
        check(np.allclose(d, want[name], atol=1e-6), 'axis %s of m%d is %s, want %s' % (name, i + 1, d, want[name]))
    # stiffness (0.4 kz, 0.4 kz, kz): the lengths in that ratio
    check(abs(np.linalg.norm(P[i, 3:6]) / np.linalg.norm(R[i, 3:6]) - 0.4) < 1e-6, 'triad lengths of m%d' % (i + 1))
ld = np.array(rows(B['LOAD']))
check(len(ld) == 1 and np.allclose(ld[0, :3] + ld[0, 3:6], corner[(1, 1, 1)], atol=1e-3), 'the force ends at its corner')
check(ld[0, 5] < 0 and abs(ld[0, 3]) < 1e-9 and abs(ld[0, 4]) < 1e-9, 'the force points down')
gr = np.array(rows(B['GROUND']))
check(len(gr) == 4 and all(any(np.allclose(g[:3], c, atol=1e-3) for g in gr) for c in at), 'the ground marks')
check("set output 'model.png'.mrb_suffix" in s and "set output 'model.svg'.mrb_suffix" in s, 'both formats')
check(s.count('set title ') >= 8, 'every panel has its title')

# --- the engine's modes against 'mrb modal' ---
freq = [float(r['f [Hz]']) for r in csv.DictReader(open(tmp + '/emodal/modal_frequencies.csv'))]
shapes = {r['dof']: r for r in csv.DictReader(open(tmp + '/emodal/modal_shapes.csv'))}
energy = list(csv.DictReader(open(tmp + '/emodal/modal_energy.csv')))
s, B = blocks(tmp + '/engine/modes.gp')
rest = segments(B['REST'])
for k in range(1, 7):
    m = re.search(r"mode %d, ([0-9.e+-]+) Hz; largest kinetic energy share ([\w.]+), ([0-9]+) %%" % k, s)
    check(m is not None, 'mode %d has no title with its frequency' % k)
    if not m:
        continue
    check(abs(float(m.group(1)) - freq[k - 1]) <= 5e-4 * freq[k - 1], 'mode %d: %s Hz, mrb modal %g' % (k, m.group(1), freq[k - 1]))
    col = [c for c in energy[0].keys() if c.startswith('mode %d ' % k) or c == 'mode %d' % k or c.startswith('mode %d [' % k)]
    if col:
        best = max(energy, key=lambda r: float(r[col[0]]))
        check(best['dof'] == m.group(2), 'mode %d: dominant %s, the energy table %s' % (k, m.group(2), best['dof']))
        check(abs(float(best[col[0]]) - float(m.group(3))) <= 0.5 + 1e-9, 'mode %d: share' % k)
    else:
        fails.append('modal_energy.csv has no column for mode %d' % k)
    moved = segments(B['M%d' % k])
    check(len(moved) == len(rest), 'mode %d: %d edges, at rest %d' % (k, len(moved), len(rest)))
    for sm, sr in zip(moved, rest):
        lm, lr = np.linalg.norm(sm[-1] - sm[0]), np.linalg.norm(sr[-1] - sr[0])
        if abs(lm - lr) > 1e-5 * max(lr, 1):
            fails.append('mode %d: an edge of %g mm drawn %g mm long: the body is not turned rigidly' % (k, lr, lm))
            break
    sc = float(re.search(r'# mode %d: scale ([0-9.e+-]+)' % k, s).group(1))
    c0 = np.zeros(3)                  # the engine's centre of mass is the origin
    c1 = np.array(rows(B['C%d' % k])[0][:3])
    phi = np.array([float(shapes['engine.' + x]['mode %d' % k]) for x in 'xyz'])
    check(np.allclose((c1 - c0) / 1e3, sc * phi, atol=1e-6 * max(1, np.abs(c1).max())),
          'mode %d: the centre of mass moves %s mm, scale x shape %s' % (k, c1, 1e3 * sc * phi))
    frames = B['A%d' % k].strip('\n').split('\n\n\n')
    check(len(frames) == 24, 'mode %d: %d frames' % (k, len(frames)))
    f6, f0 = segments(frames[6]), segments(frames[0])
    check(all(np.allclose(x, y, atol=2e-4) for x, y in zip(f6, moved)), 'mode %d: frame 6 is not the still' % k)
    check(all(np.allclose(x, y, atol=2e-4) for x, y in zip(f0, rest)), 'mode %d: frame 0 is not the rest' % k)
    g = open(tmp + '/engine/mode_%d.gif' % k, 'rb').read()
    check(g[:6] == b'GIF89a' and g[-1:] == b';', 'mode %d: not a whole GIF' % k)
    check(g.count(b'\x21\xf9\x04') == 24, 'mode %d: the GIF has %d frames' % (k, g.count(b'\x21\xf9\x04')))

# --- ParaView ---
for p in glob.glob(tmp + '/*/*.vtu') + glob.glob(tmp + '/*/*/*.vtu') + glob.glob(tmp + '/*/*.pvd'):
    try:
        ET.parse(p)
    except ET.ParseError as x:
        fails.append('%s: %s' % (p, x))
def vtu(path):
    root = ET.parse(path).getroot()
    arr = {}
    for da in root.iter('DataArray'):
        arr[da.get('Name') or 'Points'] = np.array(da.text.split(), float)
    return arr
pvd = ET.parse(tmp + '/p2/transient_2.pvd').getroot()
ds = pvd.findall('.//DataSet')
tr = list(csv.DictReader(open(tmp + '/p2/transient_2.csv')))
check(len(ds) == len(tr) == 41, '%d steps in transient_2.pvd, %d rows' % (len(ds), len(tr)))
for i in (0, 15, 40):
    check(abs(float(ds[i].get('timestep')) - float(tr[i]['time [s]'])) < 1e-12, 'step %d time' % i)
    A = vtu(os.path.join(tmp, 'p2', ds[i].get('file')))
    pts, dis = A['Points'].reshape(-1, 3), A['displacement'].reshape(-1, 3)
    q = np.array([float(tr[i]['prism.' + x + (' [m]' if x in 'xyz' else ' [rad]')]) for x in
                  ('x', 'y', 'z', 'alpha', 'beta', 'gamma')])
    c = (e[0] + e[1] + e[2]) / 2e3
    big = 0
    for j in range(8):                # the hexahedron's corners
        r = pts[j] - c
        want = q[:3] + np.cross(q[3:], r)
        big = max(big, np.abs(dis[j] - want).max())
    check(big <= 1e-9 * max(1, 1e3 * np.abs(q).max()) + 1e-12, 'step %d: corner displacement off by %g m' % (i, big))
    check(abs(A['time'][0] - float(tr[i]['time [s]'])) < 1e-12, 'step %d: its field time' % i)
mp = ET.parse(tmp + '/engine/modes.pvd').getroot().findall('.//DataSet')
check(len(mp) == 6 and [float(d.get('timestep')) for d in mp] == [1, 2, 3, 4, 5, 6], 'modes.pvd steps')
for k, d in enumerate(mp):
    A = vtu(os.path.join(tmp, 'engine', d.get('file')))
    check(abs(A['frequency'][0] - freq[k]) <= 1e-9 * freq[k], 'mode %d: field frequency %g' % (k + 1, A['frequency'][0]))
try:
    import meshio
    mm = meshio.read(tmp + '/prism/model.vtu')
    kinds = {c.type: len(c.data) for c in mm.cells}
    check(kinds.get('hexahedron') == 1 and kinds.get('line') == 4 and kinds.get('vertex') == 1, 'meshio: %s' % kinds)
    me = meshio.read(tmp + '/engine/modes_vtk/modes_000002.vtu')
    check(me.point_data['displacement'].shape == (len(me.points), 3), 'meshio: the displacement')
except ImportError:
    print('draw.sh: meshio is not installed (python3-meshio): the ParaView files were read by xml only')
# every hexahedron right-handed (positive volume) as VTK wants, also of a
# left-handed parallelepiped and of the boxes standing for given inertia;
# the point data 'body': 0 on the ground, else the body's number
for path in (tmp + '/rot/model.vtu', tmp + '/freefree/model.vtu', tmp + '/halfcar/model.vtu', tmp + '/prism/model.vtu'):
    A = vtu(path)
    pts, conn = A['Points'].reshape(-1, 3), A['connectivity'].astype(int)
    start = 0
    for o_, t_ in zip(A['offsets'].astype(int), A['types'].astype(int)):
        c = conn[start:o_]
        start = o_
        if t_ == 12:
            v = np.linalg.det(np.array([pts[c[1]] - pts[c[0]], pts[c[3]] - pts[c[0]], pts[c[4]] - pts[c[0]]]))
            check(v > 0, '%s: a hexahedron of volume %g' % (path, v))
    body = A['body'].astype(int)
    grounded = 'freefree' not in path           # the free-free model has no ground
    check(body.min() >= 0 and body.max() >= 1 and ((body == 0).any() == grounded),
          '%s: point data body %s' % (path, sorted(set(body))))
# a mode drawn turns no body more than 0.35 rad: the knob's edges at rest and displaced
s, B = blocks(tmp + '/rot/modes.gp')
rest = segments(B['REST'])
for k in range(1, 9):
    moved = segments(B['M%d' % k])
    worst = 0
    for a_, b_ in zip(rest, moved):
        u, w = a_[-1] - a_[0], b_[-1] - b_[0]
        if np.linalg.norm(u) > 1e-9:
            worst = max(worst, math.acos(max(-1, min(1, u @ w / (np.linalg.norm(u) * np.linalg.norm(w))))))
    check(worst <= 0.35 + 1e-3, 'mode %d turns an edge %.3f rad' % (k, worst))
# the hostile title is in the script as text
hs = open(tmp + '/h/draw.gp', encoding='utf-8').read()
check("system(\u2019touch PWNED\u2019)" in hs, 'the hostile title is not in draw.gp as text')
for f in fails:
    print('FAIL:', f)
sys.exit(1 if fails else 0)
EOP


# the options
expect 2 "--modes without draw" -- "$MRB" --modes check "$top_srcdir/models/prism.mrb"
has "$tmp/err" "--modes goes with the command draw" "--modes without draw"
expect 2 "--modes=0" -- "$MRB" --modes=0 draw "$top_srcdir/models/prism.mrb" -o "$tmp/x"
has "$tmp/err" "--modes=N expects a whole number of modes from 1 to 100000" "--modes=0"
expect 0 "mrb help draw" -- "$MRB" help draw
has "$tmp/out" "model.png" "mrb help draw"
expect 3 "output vtk where it has no meaning" -- "$MRB" check "$top_srcdir/tests/errors/analysis-modal-output.mrb"
{ cat "$top_srcdir/models/prism.mrb"
  echo 'analysis transient { end 5 s; step 0.1 ms; output vtk }'; } > "$tmp/prism3.mrb"
expect 1 "a ParaView series beyond --max-output" -- "$MRB" -q --max-output 20 run "$tmp/prism3.mrb" -o "$tmp/big"
has "$tmp/err" "the ParaView series ('output vtk', 'mrb draw --modes') would write" "--max-output"
# mrb draw checks its own scripts' size before it writes anything
expect 1 "mrb draw beyond --max-output" -- "$MRB" -q --max-output 1 draw --modes=6 -D NX=30 -D NY=30 \
    "$top_srcdir/models/grid.mrb" -o "$tmp/gbig"
has "$tmp/err" "mrb draw's figures (draw.gp, modes.gp) would write" "mrb draw's --max-output"
[ -e "$tmp/gbig/draw.gp" ] && bad "mrb draw wrote draw.gp beyond --max-output" || ok

# an interrupted transient keeps the earlier whole series, and says where the new steps are
expect 0 "a whole series first" -- "$MRB" -q run "$tmp/prism2.mrb" -o "$tmp/intr"
before=$(cksum <"$tmp/intr/transient_2.pvd")
{ cat "$top_srcdir/models/prism.mrb"
  echo 'analysis transient { end 400 s; step 1 ms; output vtk }'; } > "$tmp/prism4.mrb"
"$MRB" -q --no-plot run "$tmp/prism4.mrb" -o "$tmp/intr" >"$tmp/out" 2>"$tmp/err" &
pid=$!
sleep 3
kill -INT $pid
wait $pid
[ "$(cksum <"$tmp/intr/transient_2.pvd")" = "$before" ] && ok || bad "the interrupted run changed the whole series"
if [ -s "$tmp/intr/transient_2.partial.pvd" ] && [ -d "$tmp/intr/transient_2.partial_vtk" ]; then ok; else
    bad "no transient_2.partial.pvd after the interrupt"; sed 's/^/  /' "$tmp/err"; fi
has "$tmp/err" "transient_2.partial.pvd" "the interrupt names the partial series"
[ "$(ls "$tmp/intr/transient_2_vtk" | wc -l)" -eq 41 ] && ok || bad "the whole series' steps changed"
ls -d "$tmp/intr"/*.tmp.* >/dev/null 2>&1 && bad "a temporary folder is left" || ok

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

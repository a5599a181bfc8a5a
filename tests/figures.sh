#!/bin/sh
# figures.sh -- the figures carry what the analysis asked for, read from
# their gnuplot scripts and, with gnuplot, from the SVG files drawn: the
# accelerations (in gn when 'units' says so), the points and the mounts'
# forces of a transient; the shaded pulse windows of the loads and of the
# base with their legend; legends that name only the curves drawn; a long
# title wrapped by words within the figure; the labels of a modal figure of
# many modes apart; and the scripts run again by hand.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
. "$top_srcdir/tests/lib.sh"
command -v python3 >/dev/null 2>&1 || { echo "figures.sh: python3 is not installed: skipped"; exit 77; }
have_gnuplot=0
command -v gnuplot >/dev/null 2>&1 && have_gnuplot=1
[ "$have_gnuplot" = 1 ] || echo "figures.sh: gnuplot is not installed: the SVG checks are skipped"

# svgtext SVG...: each text of the SVG files as x0 y0 x1 y1 size text, its
# box estimated (a character 0.58 of the font size wide, rotated texts
# turned), one a line; the file's width first, as "width W"
svgtext() {
    python3 - "$@" <<'EOP'
import re, sys, html
for path in sys.argv[1:]:
    s = open(path, encoding='utf-8').read()
    print('width', re.search(r'width="(\d+)"', s).group(1))
    for m in re.finditer(r'<g transform="translate\(([-\d.]+),([-\d.]+)\)( rotate\((-?\d+)\))?"[^>]*'
                         r'font-size="([\d.]+)"[^>]*text-anchor="(\w+)">\s*<text>(.*?)</text>', s, re.S):
        x, y, rot, size, anchor = float(m[1]), float(m[2]), int(m[4] or 0) % 180, float(m[5]), m[6]
        text = html.unescape(re.sub(r'<[^>]*>', '', m[7]))
        if not text.strip():
            continue
        w = 0.58 * size * len(text)
        a = {'start': 0, 'middle': 0.5, 'end': 1}[anchor]
        along, across = (-a * w, (1 - a) * w), (-0.75 * size, 0.25 * size)
        if rot:          # upright: along the text is up the page
            box = (x + across[0], y - along[1], x + across[1], y - along[0])
        else:
            box = (x + along[0], y + across[0], x + along[1], y + across[1])
        print('%.1f %.1f %.1f %.1f %g %s' % (box + (size, text)))
EOP
}

# apart SVG: no two texts of the SVG overlap (by more than a pixel)
apart() {
    svgtext "$1" | python3 -c '
import sys
boxes = []
for line in sys.stdin:
    f = line.split(" ", 5)
    if f[0] != "width":
        boxes.append(tuple(map(float, f[:4])) + (f[5].strip(),))
boxes.sort()
bad = 0
for i, a in enumerate(boxes):
    for b in boxes[i + 1:]:
        if b[0] > a[2] - 1:
            break
        if min(a[3], b[3]) - max(a[1], b[1]) > 1 and min(a[2], b[2]) - max(a[0], b[0]) > 1:
            bad += 1
            if bad <= 5:
                print("overlap: %r and %r" % (a[4], b[4]))
sys.exit(bad > 0)'
}

# ---- a transient that asks for accelerations in gn, a point and the mounts' forces -------
title=$(python3 -c "print(' '.join(['Isolation of a heavy cabinet, with a title long enough to need three lines'] * 3)[:200])")
cat >"$tmp/tr.mrb" <<EOM
title "$title"
body b { shape box(0.4, 0.3, 0.2); density 1000 }
mount m { connect ground to b at b.bottom; stiffness 1e5; damping 50; rotational stiffness 1e3 }
load hit { on b; force (0, 0, -100 N) * rect(start = 10 ms, width = 5 ms) }
base shake { acceleration (0, 0, 2 gn) * halfsine(start = 40 ms, width = 10 ms) }
analysis transient {
  end 0.2 s; step 1 ms; output acceleration; point p at b.corner(1, 1, 1); output mounts; units "mm gn"
}
EOM
expect 0 "a transient with accelerations, a point and mount forces" -- "$MRB" -q --no-plot transient "$tmp/tr.mrb" -o "$tmp/tr"
gp=$tmp/tr/transient.gp
prime=$(printf '\342\200\231')         # a ' in a script's string is written as U+2019
# plotted IN FILE LABEL: the script plots the CSV column named LABEL
plotted() {
    k=$(head -1 "$tmp/tr/transient.csv" | tr , '\n' | grep -nxF -- "$3" | cut -d: -f1)
    [ -n "$k" ] && grep -q "(column($k)\*" "$2" && ok || bad "$1: column '$3' ($k) is not plotted in $2"
}
plotted "the body's acceleration" "$gp" "b.z'' [gn]"
plotted "the body's rotational acceleration" "$gp" "b.alpha'' [rad/s^2]"
plotted "the point's motion" "$gp" "p.z [mm]"
plotted "the point's acceleration" "$gp" "p.z'' [gn]"
plotted "the mount's force" "$gp" "m.FR [N]"
plotted "the body's displacement" "$gp" "b.z [mm]"
has "$gp" "set ylabel 'z${prime}${prime} [gn]'" "the acceleration's axis in gn, as 'units' asks"
# the mount under the centre and the loads along z leave x, y and the
# rotations exactly at rest: their panels say so on a fixed scale, z's not
has "$gp" "set label 2 'no motion' at graph 0.5, 0.85 center" "a coordinate that never moves is said to"
k=$(head -1 "$tmp/tr/transient.csv" | tr , '\n' | grep -nxF -- "b.z [mm]" | cut -d: -f1)
awk -v k="$k" 'index($0, "(column(" k ")*") { exit prev ~ /^set label 2/ } { prev = $0 }' "$gp" && ok ||
    bad "the moving coordinate b.z is drawn as if at rest"
has "$gp" "set ylabel 'p acceleration [gn]'" "the point's acceleration in gn"
has "$gp" "set ylabel 'm force [N]'" "the mount's force named on its axis"
has "$gp" "'transient-points.svg'" "a figure of the points"
has "$gp" "'transient-mounts.svg'" "a figure of the mounts"
# the windows: the load's rect from 10 to 15 ms, the base's halfsine from 40 to 50 ms, each in the legend
has "$gp" "set object 1 rect from 10, graph 0 to 15, graph 1 behind fillcolor rgb '#fde3c8'" "the load's pulse shaded"
has "$gp" "set object 2 rect from 40, graph 0 to 50, graph 1 behind fillcolor rgb '#d5e5f5'" "the base's pulse shaded"
has "$gp" "keyentry with boxes fillcolor rgb '#fde3c8' fillstyle solid 1.0 noborder title 'load pulse'" "the load's pulse in the legend"
has "$gp" "keyentry with boxes fillcolor rgb '#d5e5f5' fillstyle solid 1.0 noborder title 'base pulse'" "the base's pulse in the legend"
# the 200-character title: lines of whole words, at most 78 characters, then what the figure shows
python3 - "$gp" "$title" <<'EOP' && ok || bad "the long title is not wrapped by words into lines of at most 78 characters"
import re, sys
gp, title = open(sys.argv[1], encoding='utf-8').read(), sys.argv[2]
line = next(l for l in gp.splitlines() if l.startswith('set multiplot layout') and 'body b' in l)
parts = re.findall(r"'([^']*)'", line.split(' title ', 1)[1].rsplit(' font ', 1)[0])
ok = len(parts) >= 3 and all(len(p) <= 78 for p in parts) and ' '.join(parts[:-1]) == title + ':' \
     and parts[-1] == 'response of body b'
print(parts) if not ok else None
sys.exit(not ok)
EOP

# ---- a frequency response in which only z moves: its legends name z alone ----------------
cat >"$tmp/fr.mrb" <<'EOM'
body b { mass 10 kg; inertia (1, 1, 1) }
mount m { connect ground to b at b.cg; stiffness 1e5; damping 80; rotational stiffness 1e4 }
load f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz) }
analysis frequency { from 5 Hz to 50 Hz; points 20 }
EOM
expect 0 "a frequency response along z" -- "$MRB" -q --no-plot frequency "$tmp/fr.mrb" -o "$tmp/fr"
has "$tmp/fr/frequency.gp" "title 'z'" "the curve drawn is in the legend"
hasnt "$tmp/fr/frequency.gp" "title 'x'" "x does not move: not in the legend"
hasnt "$tmp/fr/frequency.gp" "title 'y'" "y does not move: not in the legend"

# ---- a frequency response that asks for accelerations in gn, a point and the mounts' forces --
cat >"$tmp/fa.mrb" <<'EOM'
body b { shape box(0.4, 0.3, 0.2); density 1000 }
mount m { connect ground to b at b.bottom; stiffness 1e5; damping 50; rotational stiffness 1e3 }
load f { on b at b.corner(1, 1, 1); force (0, 50 N, 100 N) * sine(freq = 5 Hz) }
analysis frequency {
  from 2 Hz to 50 Hz; points 40; log; output acceleration; point p at b.corner(1, 1, 1); output mounts
  units "mm gn"
}
EOM
expect 0 "a frequency response with accelerations, a point and mount forces" -- \
    "$MRB" -q --no-plot frequency "$tmp/fa.mrb" -o "$tmp/fa"
# fplotted WHAT LABEL: frequency.gp draws the amplitude column named LABEL
fplotted() {
    k=$(head -1 "$tmp/fa/frequency.csv" | tr , '\n' | grep -nxF -- "$2" | cut -d: -f1)
    [ -n "$k" ] && grep -q "using 1:(column($k) > 0 ? column($k) : 1/0)" "$tmp/fa/frequency.gp" && ok ||
        bad "$1: column '$2' ($k) is not plotted in frequency.gp"
}
fplotted "the body's displacement" "b.z amplitude [mm]"
fplotted "the body's acceleration" "b.z'' amplitude [gn]"
fplotted "the body's rotational acceleration" "b.alpha'' amplitude [rad/s^2]"
fplotted "the point's motion" "p.z amplitude [mm]"
fplotted "the point's acceleration" "p.y'' amplitude [gn]"
fplotted "the mount's force" "m.FR amplitude [N]"
has "$tmp/fa/frequency.gp" "set ylabel 'acceleration amplitude [gn]'" "the body's acceleration axis in gn"
has "$tmp/fa/frequency.gp" "set ylabel 'p acceleration amplitude [gn]'" "the point's acceleration axis in gn"
has "$tmp/fa/frequency.gp" "set ylabel 'm force amplitude [N]'" "the mount's force named on its axis"
has "$tmp/fa/frequency.gp" "'frequency-points.svg'" "a figure of the points"
has "$tmp/fa/frequency.gp" "'frequency-mounts.svg'" "a figure of the mounts"

# ---- a modal figure of 48 modes: a chain of 8 bodies ----------------------------------------
{
    echo 'title "Chain of 8 blocks for the modal figure"'
    for i in 1 2 3 4 5 6 7 8; do
        echo "body b$i { mass $((10 + i)) kg; inertia (0.3, 0.$((3 + i % 2)), 0.5); at ($i, 0, 0) }"
    done
    echo 'mount g0 { connect ground to b1 at (0.5, 0, 0); stiffness (1e5, 2e5, 3e5); rotational stiffness (1e3, 2e3, 3e3) }'
    for i in 1 2 3 4 5 6 7; do
        echo "mount c$i { connect b$i to b$((i + 1)) at ($i.5, 0, 0); stiffness (1e5, 2e5, 3e5); rotational stiffness (1e3, 2e3, 3e3) }"
    done
    echo 'mount g8 { connect b8 to ground at (8.5, 0, 0); stiffness (1e5, 2e5, 3e5); rotational stiffness (1e3, 2e3, 3e3) }'
    echo 'analysis modal'
} >"$tmp/chain.mrb"
expect 0 "the modes of a chain of 8 bodies" -- "$MRB" -q modal "$tmp/chain.mrb" -o "$tmp/chain"

if [ "$have_gnuplot" = 1 ]; then
    [ -s "$tmp/chain/modal.svg" ] && ok || bad "the modal figure is drawn"
    apart "$tmp/chain/modal.svg" && ok || bad "the labels of the modal figure of 48 modes overlap"
    # a few modes keep every label and the energies in the cells
    expect 0 "the modes of the genset" -- "$MRB" -q modal "$top_srcdir/models/genset.mrb" -o "$tmp/genset"
    apart "$tmp/genset/modal.svg" && ok || bad "the labels of the modal figure of 6 modes overlap"
    svgtext "$tmp/genset/modal.svg" >"$tmp/text"
    for k in 1 2 3 4 5 6; do
        grep -q " $k\$" "$tmp/text" && ok || bad "mode $k is labelled"
    done
    # the transient's figures drawn, by hand in their folder as mrb draws them
    (cd "$tmp/tr" && gnuplot transient.gp) >"$tmp/out" 2>&1 && ok || bad "gnuplot transient.gp by hand"
    for fig in transient_b transient-points transient-mounts; do
        [ -s "$tmp/tr/$fig.png" ] && [ -s "$tmp/tr/$fig.svg" ] && ok || bad "$fig drawn"
    done
    svgtext "$tmp/tr/transient_b.svg" >"$tmp/text"
    has "$tmp/text" " load pulse" "the load's pulse in the drawn legend"
    has "$tmp/text" " base pulse" "the base's pulse in the drawn legend"
    has "$tmp/text" " z${prime}${prime} [gn]" "the acceleration's axis drawn in gn"
    # every line of the title within the figure and at most 78 characters
    awk '$1 == "width" { w = $2; next } $5 == 14 { n++; if ($1 < 0 || $3 > w || length($0) - length($1 $2 $3 $4 $5) - 5 > 78) bad++ }
         END { exit !(n >= 4 && !bad) }' "$tmp/text" && ok || bad "the title's lines are not within the figure"
    svgtext "$tmp/tr/transient-points.svg" >"$tmp/text"
    has "$tmp/text" " p acceleration [gn]" "the point's acceleration drawn"
    svgtext "$tmp/tr/transient-mounts.svg" >"$tmp/text"
    has "$tmp/text" " FR" "the mount's force drawn, its components in the legend"
    apart "$tmp/tr/transient_b.svg" && ok || bad "the texts of the transient's figure overlap"
    # the frequency response's legends: only the curves drawn
    (cd "$tmp/fr" && gnuplot frequency.gp) >"$tmp/out" 2>&1 && ok || bad "gnuplot frequency.gp by hand"
    (cd "$tmp/fa" && gnuplot frequency.gp) >"$tmp/out" 2>&1 && ok || bad "gnuplot frequency.gp of the points and mounts"
    svgtext "$tmp/fa/frequency-mounts.svg" "$tmp/fa/frequency-points.svg" "$tmp/fa/frequency_b.svg" >"$tmp/text"
    for t in "m force amplitude [N]" "FR" "p acceleration amplitude [gn]" "acceleration amplitude [gn]"; do
        grep -qF -- " $t" "$tmp/text" && ok || bad "the frequency figures do not show '$t'"
    done
    svgtext "$tmp/fr/frequency_b.svg" >"$tmp/text"
    has "$tmp/text" " z" "z in the drawn legend"
    hasnt "$tmp/text" " x" "x, not drawn, not in the drawn legend"
    hasnt "$tmp/text" " alpha" "alpha, not drawn, not in the drawn legend"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

#!/usr/bin/env bash
# Renders every --plot kind with librsvg (rsvg-convert) and ImageMagick (convert) and checks
# that the data are drawn: inside the first panel's plotting area, the picture must differ
# from the same plot with its data group removed (axes, grid, markers and legend only) by
# at least MIN_PIXELS pixels. Also checks that --plot FILE.png writes a PNG of the SVG's size.
set -euo pipefail
cd "$(dirname "$0")/.."

MIN_PIXELS=${MIN_PIXELS:-400}

if ! command -v rsvg-convert >/dev/null || ! dpkg -s imagemagick >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq librsvg2-bin imagemagick >/dev/null
fi
# Debian's ImageMagick 6 binary, not whatever else is called `convert` on the PATH
IM=convert
for c in /usr/bin/convert-im6.q16 /usr/bin/convert; do
    if [ -x "$c" ]; then IM=$c; break; fi
done
COMPARE=compare
for c in /usr/bin/compare-im6.q16 /usr/bin/compare; do
    if [ -x "$c" ]; then COMPARE=$c; break; fi
done

cargo build --release --quiet
BIN=target/release/spanfe
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

passed=0
failed=0

# first panel's plotting area as WxH+X+Y, from its <rect class="frame">, two pixels inside
# the frame line on every side
area() {
    grep -m1 'class="frame"' "$1" |
        sed -E 's/.* x="([0-9.]+)" y="([0-9.]+)" width="([0-9.]+)" height="([0-9.]+)".*/\1 \2 \3 \4/' |
        awk '{ printf "%dx%d+%d+%d", $3 - 4, $4 - 4, $1 + 2, $2 + 2 }'
}

render() { # renderer svg png
    case $1 in
        rsvg) rsvg-convert -b white -o "$3" "$2" ;;
        im) "$IM" -background white "$2" "$3" ;;
    esac
}

check() { # name svg
    local name=$1 svg=$2 bare=${2%.svg}-axes.svg
    sed '/<g class="data">/,/^<\/g>$/d' "$svg" >"$bare"
    if cmp -s "$svg" "$bare"; then
        echo "FAIL $name: no data group in the SVG"
        failed=$((failed + 1))
        return
    fi
    local crop
    crop=$(area "$svg")
    for r in rsvg im; do
        local a=$OUT/$name-$r.png b=$OUT/$name-$r-axes.png n
        render $r "$svg" "$a"
        render $r "$bare" "$b"
        "$IM" "$a" -crop "$crop" +repage "$a"
        "$IM" "$b" -crop "$crop" +repage "$b"
        n=$("$COMPARE" -metric AE -fuzz 10% "$a" "$b" null: 2>&1 || true)
        n=${n%% *}
        if [ "${n%.*}" -ge "$MIN_PIXELS" ] 2>/dev/null; then
            echo "ok   $name ($r): $n data pixels in the $crop plot area"
            passed=$((passed + 1))
        else
            echo "FAIL $name ($r): $n data pixels in the $crop plot area (want ≥ $MIN_PIXELS)"
            failed=$((failed + 1))
        fi
    done
}

robot=models/bench-final-robot.toml
$BIN modes $robot --count 8 --plot "$OUT/modes.svg" >/dev/null
$BIN modes models/drake-300m.toml --count 12 --modes 1,6,12 --x-range 0:60 \
    --plot "$OUT/modes-zoom.svg" >/dev/null
$BIN harmonic $robot --plot "$OUT/harmonic.svg" >/dev/null
$BIN sweep $robot --from 5 --to 40 --step 0.25 --probe 1.0 --probe 2.5 \
    --plot "$OUT/sweep.svg" >/dev/null
$BIN track $robot --strategy all --plot "$OUT/track.svg" >/dev/null
$BIN transient $robot --duration 0.5 --plot "$OUT/transient.svg" >/dev/null
$BIN study studies/figure-2.20.toml --format csv --plot "$OUT/study.svg" >/dev/null
# a grid of 7 × 3 configurations: drawn as a heat map
cat >"$OUT/grid.toml" <<TOML
model = "$PWD/models/bench-final.toml"
[device]
name = "mass"
position = 0.915
mass = 0.1
[[axis]]
key = "mass"
values = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35]
[[axis]]
key = "position"
values = [0.915, 1.83, 2.745]
[output]
modes = [1, 2]
mode = 2
TOML
$BIN study "$OUT/grid.toml" --format csv --plot "$OUT/heatmap.svg" --plot-column f2_hz >/dev/null
$BIN validate table-2.3 --report "$OUT/report" >/dev/null
for p in modes modes-zoom harmonic sweep track transient study heatmap; do
    check "$p" "$OUT/$p.svg"
done
for svg in "$OUT"/report/*.svg; do
    check "report-$(basename "${svg%.svg}")" "$svg"
done

# PNG output, rendered in-process: a PNG of the SVG's size
$BIN modes $robot --count 8 --plot "$OUT/modes.png" >/dev/null
size=$("$IM" identify -format '%m %wx%h' "$OUT/modes.png" 2>/dev/null ||
    identify -format '%m %wx%h' "$OUT/modes.png")
want=$(sed -nE '0,/<svg /s/.*<svg [^>]*width="([0-9.]+)" height="([0-9.]+)".*/PNG \1x\2/p' "$OUT/modes.svg")
if [ "$size" = "$want" ]; then
    echo "ok   modes.png: $size"
    passed=$((passed + 1))
else
    echo "FAIL modes.png: '$size', want '$want'"
    failed=$((failed + 1))
fi

echo "plot-test: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

#!/usr/bin/env bash
# Regenerate the snapshots in docs/results from the current release build, each from the
# command the docs name for it, or (--check) compare them with a fresh run and list those
# the running code no longer gives.
#
#   scripts/results.sh [--check] [GROUP...]
#
# GROUP: slant, frame_sweep, curving, twist, stability (about 3 min on 2 cores), profile
# (the profile-level stability study, about 15 min). Default: all but profile.
# stability_study_scan.md and stability_study_ensemble.md are measurements of the methods
# on an older model (their first line says which) and are not regenerated.
set -euo pipefail
cd "$(dirname "$0")/.."

check=0
if [[ ${1:-} == --check ]]; then
    check=1
    shift
fi
groups=("$@")
if [[ ${#groups[@]} -eq 0 ]]; then
    groups=(slant frame_sweep curving twist stability)
fi

cargo build --release --quiet --bin raildyn
bin=$PWD/target/release/raildyn
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# write FILE: the snapshot's new text arrives on stdin
write() {
    local name=$1
    cat > "$work/$name"
}

for g in "${groups[@]}"; do
    case $g in
    slant)
        for load in tare laden; do
            table=$([[ $load == tare ]] && echo 4.1 || echo 4.2)
            {
                printf '# Slant tests, %s (Table %s): `raildyn slant --load %s`\n\n```text\n' \
                    "$load" "$table" "$load"
                "$bin" slant --load "$load" 2>/dev/null
                printf '```\n'
            } | write "slant_$load.md"
        done
        ;;
    frame_sweep)
        for load in tare laden; do
            "$bin" slant --load "$load" --frame-sweep 2>/dev/null | write "frame_sweep_$load.md"
        done
        ;;
    curving)
        "$bin" curving --tables 2>/dev/null | write curving_tables.md
        ;;
    twist)
        "$bin" twist-derailment 2>/dev/null | write twist_derailment.md
        ;;
    stability)
        "$bin" stability --study all --out "$work/study" >/dev/null
        cp "$work/study/tables.md" "$work/stability_study.md"
        ;;
    profile)
        "$bin" stability --study all --load both --contact profile --duration 8 \
            --range 5 100 --start 40 10 --out "$work/profile" >/dev/null
        cp "$work/profile/tables.md" "$work/stability_study_profile.md"
        ;;
    *)
        echo "results.sh: unknown group '$g' (slant, frame_sweep, curving, twist, stability, profile)" >&2
        exit 2
        ;;
    esac
done

status=0
for f in "$work"/*.md; do
    name=$(basename "$f")
    if [[ $check == 1 ]]; then
        if ! cmp -s "$f" "docs/results/$name"; then
            echo "docs/results/$name differs from the running code:"
            diff "docs/results/$name" "$f" | head -20 || true
            status=1
        fi
    else
        cp "$f" "docs/results/$name"
        echo "docs/results/$name written"
    fi
done
exit $status

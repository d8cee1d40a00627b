#!/bin/bash
# usage: oracle.sh DIR > expected.tsv
# Slugs' answers on every .structuredslugs in DIR under both initial-state semantics,
# with the default semantics' wall time and peak RSS (GNU time). Needs SLUGS and
# SLUGS_COMPILER (Slugs' StructuredSlugsParser/compiler.py); TMO seconds per run (120).
set -u
dir=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "file\tslugs\tslugs_robotics\tslugs_seconds\tslugs_rss_mb\n"
for f in "$dir"/*.structuredslugs; do
  [ -f "$f" ] || continue
  python3 "$SLUGS_COMPILER" "$f" > "$tmp/c.slugsin" 2>/dev/null \
    || { printf "%s\tcompile-error\t-\t-\t-\n" "${f##*/}"; continue; }
  s=$(date +%s.%N)
  /usr/bin/time -f %M -o "$tmp/rss" timeout "${TMO:-120}" "$SLUGS" "$tmp/c.slugsin" > "$tmp/out" 2>&1
  e=$(date +%s.%N)
  a=$(grep -o "is realizable\|is unrealizable" "$tmp/out")
  b=$(timeout "${TMO:-120}" "$SLUGS" --sysInitRoboticsSemantics "$tmp/c.slugsin" 2>&1 \
      | grep -o "is realizable\|is unrealizable")
  rss=$(tail -1 "$tmp/rss")
  printf "%s\t%s\t%s\t%.3f\t%.1f\n" "${f##*/}" "${a#is }" "${b#is }" \
    "$(echo "$e - $s" | bc -l)" "$(echo "$rss / 1024" | bc -l)"
done

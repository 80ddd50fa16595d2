#!/bin/sh
# Seeds fuzz/corpus/<target>/ with the ingest fixtures (prefixed by the flags byte the text
# targets read first) so the fuzzer starts from valid files. Run from the repository root or
# from fuzz/. The corpus directory is gitignored.
set -eu
cd "$(dirname "$0")"
data=../tests/data/ingest
seed() { # target file flags-byte-octal
    mkdir -p "corpus/$1"
    out="corpus/$1/$(basename "$2").$3"
    { printf "\\$3"; cat "$2"; } > "$out"
}
for f in "$data"/*/*.csv; do seed csv_parser "$f" 000; seed csv_parser "$f" 001; done
for f in "$data"/*/*.json; do seed json_parser "$f" 000; seed json_parser "$f" 001; done
for f in "$data"/*/*.ti3 "$data"/*/*.txt "$data"/*/*.cgats; do
    [ -f "$f" ] && seed cgats_parser "$f" 000
done
mkdir -p corpus/bundle_reader
# The bundle target edits a built-in example bundle; an empty input is a fine seed.
: > corpus/bundle_reader/empty
echo "seeded: $(ls corpus/*/ | wc -l) files"

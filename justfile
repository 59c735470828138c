# Recipes for everyday work. `just --list` shows them.

# Build everything in release.
build:
    cargo build --workspace --release

# The test suite (what CI runs after fmt and clippy).
test:
    cargo test --workspace

# Formatting and lints, as CI checks them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# Benchmarks of every stage (divan), in release.
bench:
    cargo bench -p macc-suite
    cargo bench -p macc-cbs
    cargo bench -p macc-alloc
    cargo bench -p macc-adg

# Solve a whole suite in parallel, e.g. `just batch ../shared/suites/dars24-random-200 auto`.
batch suite robots="auto" jobs="2":
    mkdir -p out
    cargo run --release -p macc -- batch {{suite}} --robots {{robots}} --jobs {{jobs}} --out out/$(basename {{suite}})-{{robots}}.jsonl --csv out/$(basename {{suite}})-{{robots}}.csv

# Recipes for everyday work. `just --list` shows them.

# Build everything in release.
build:
    cargo build --workspace --release

# The default test tier (the README's test command): the repository's own data only.
test:
    cargo test --workspace

# Both test tiers: adds the tests over the published data (../shared or MACC_SHARED; docs/data.md).
test-published:
    cargo test --workspace --features published-data

# Formatting, lints and docs, as CI checks them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings
    RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

# Benchmarks of every stage (divan), in release.
bench:
    cargo bench -p macc-suite
    cargo bench -p macc-cbs
    cargo bench -p macc-alloc
    cargo bench -p macc-adg

# Solve a whole suite in parallel, e.g. `just batch scenarios/suites/random-10x10x5-15 auto`.
batch suite robots="auto" jobs="2":
    mkdir -p out
    cargo run --release -p macc -- batch {{suite}} --robots {{robots}} --jobs {{jobs}} --out out/$(basename {{suite}})-{{robots}}.jsonl --csv out/$(basename {{suite}})-{{robots}}.csv

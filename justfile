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

# The real check of the Slurm array job: a one-node Slurm cluster (Debian's slurmctld, slurmd,
# munge; root) runs three shards of a repository suite, `macc report` merges them, and the merge
# must equal an unsharded `macc batch` (see docs/cluster.md).
slurm-check suite="scenarios/suites/random-8x8x4-10":
    cargo build --release -p macc --locked
    contrib/slurm/check-one-node.sh {{suite}}

# Merge the JSON lines of batch runs (e.g. shards): summary, CSV and HTML plots.
report +runs:
    cargo run --release -p macc -- report {{runs}} --csv out/report.csv --html out/report.html

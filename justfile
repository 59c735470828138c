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

# The real check of the Slurm array job: a one-node Slurm cluster (Debian's slurmctld, slurmd,
# munge; root) runs three shards of a repository suite, `macc report` merges them, and the merge
# must equal an unsharded `macc batch` (see docs/cluster.md).
slurm-check suite="scenarios/generated/random-8x8x4-10":
    cargo build --release -p macc --locked
    contrib/slurm/check-one-node.sh {{suite}}

# Merge the JSON lines of batch runs (e.g. shards): summary, CSV and HTML plots.
report +runs:
    cargo run --release -p macc -- report {{runs}} --csv out/report.csv --html out/report.html

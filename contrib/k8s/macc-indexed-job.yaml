# A suite solved by a Kubernetes Indexed Job: pod K of N runs
# `macc batch SUITE --shard K/N --out /results/shard-K.jsonl --resume`, with K from
# JOB_COMPLETION_INDEX. Set `completions` and `parallelism` (N and how many run at once), the
# image (one with the macc binary and the suite; e.g. built from the repository with
# `cargo install --path crates/macc`), and a volume the pods share for /results. Merge with
# `macc report /results/shard-*.jsonl --suite SUITE` once the Job is complete
# (`kubectl wait --for=condition=complete job/macc-batch`). See docs/cluster.md.
apiVersion: batch/v1
kind: Job
metadata:
  name: macc-batch
spec:
  completionMode: Indexed
  completions: 3
  parallelism: 3
  backoffLimit: 6
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: macc
          image: macc:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec macc batch /suites/random-8x8x4-10
              --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --jobs 1
              --out "/results/shard-$JOB_COMPLETION_INDEX.jsonl"
              --resume
          env:
            # Must equal spec.completions.
            - name: SHARDS
              value: "3"
          resources:
            requests:
              cpu: "1"
              memory: 3Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: macc-results

# A design study as a Kubernetes Indexed Job: pod k runs shard k of `completions`
# (JOB_COMPLETION_INDEX, set by Kubernetes, and MICROLANCET_SHARD_COUNT, which must equal
# `completions`: an Indexed Job does not expose its completions to the pod). Every pod writes
# its shard table to a shared volume; a retried pod resumes its own table.
#
#   kubectl apply -f examples/study-indexed-job.yaml
#   kubectl wait --for=condition=complete job/microlancet-study --timeout=24h
#   microlancet study merge /data/lumen-study.parquet /data/lumen-study-shard-*-of-4.parquet
apiVersion: batch/v1
kind: Job
metadata:
  name: microlancet-study
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: study
          # An image holding the `microlancet` binary and the scenes/ folder.
          image: ghcr.io/microlancet/microlancet:latest
          env:
            - name: MICROLANCET_SHARD_COUNT
              value: "4"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              microlancet study /scenes/lumen-study.toml --threads 2
              --out /data/lumen-study-shard-${JOB_COMPLETION_INDEX}-of-${MICROLANCET_SHARD_COUNT}.parquet
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: microlancet-study-data

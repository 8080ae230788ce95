# The paper's experiment as a Kubernetes Indexed Job of 4 shards (docs/SWEEPS.md), then a merge
# Job (paper-merge.yaml). Needs Kubernetes 1.29 or later (backoffLimitPerIndex and
# podReplacementPolicy are beta there, on by default; an older API server drops them silently).
# The image (assets/sweeps/Dockerfile) holds the binary at /habitbot/habitbot with assets/ and
# maps/ beside it; the claim `habitbot-results` below holds every shard's folder and the merged
# output, and needs a storage class that offers ReadWriteMany.
#
#     kubectl apply -f assets/sweeps/paper-job.yaml
#     # until the Job is Complete or Failed (docs/SWEEPS.md has a loop that waits for either)
#     kubectl apply -f assets/sweeps/paper-merge.yaml
#
# Each pod runs the shard of its JOB_COMPLETION_INDEX (Kubernetes sets it; --shards gives the
# count, which the pod is not told). A failed pod is retried with the same index, and a shard
# already done is skipped. To resume a Job that failed, delete it (the claim keeps the shards)
# and apply this file again: only the unfinished shards run.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: habitbot-results
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests: { storage: 5Gi }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: habitbot-paper
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  # A pod replaced only once it has stopped: two pods of one index would write one folder.
  podReplacementPolicy: Failed
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: habitbot:latest
          # A locally built image is not pulled (`:latest` alone would always pull).
          imagePullPolicy: IfNotPresent
          workingDir: /habitbot
          command: ["/bin/sh", "-c"]
          args:
            - >-
              ./habitbot experiment --config assets/experiments/paper.toml --shards 4
              --out /results/paper-shards/shard-$(JOB_COMPLETION_INDEX)
          env:
            # rayon would take every core of the node, not the two requested.
            - { name: RAYON_NUM_THREADS, value: "2" }
          resources:
            requests: { cpu: "2", memory: 2Gi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: habitbot-results }

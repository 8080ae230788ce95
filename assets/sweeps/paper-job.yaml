# The paper's experiment as a Kubernetes Indexed Job of 4 shards (docs/SWEEPS.md), then a merge
# Job. The image holds the binary at /habitbot/habitbot with assets/ and maps/ beside it; the
# volume `results` (a ReadWriteMany claim) holds every shard's folder and the merged output.
#
#     kubectl apply -f assets/sweeps/paper-job.yaml
#     kubectl wait --for=condition=complete job/habitbot-paper --timeout=4h
#     kubectl apply -f assets/sweeps/paper-merge.yaml
#
# Each pod runs the shard of its JOB_COMPLETION_INDEX (Kubernetes sets it; --shards gives the
# count, which the pod is not told). A failed pod is retried with the same index, and a shard
# already done is skipped.
apiVersion: batch/v1
kind: Job
metadata:
  name: habitbot-paper
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: habitbot:latest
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

# The merge of the Indexed Job in paper-job.yaml, once it is complete (docs/SWEEPS.md). A merge
# that fails (a shard missing, say) fails the same way again, so it is not retried; delete the
# Job to run it again.
apiVersion: batch/v1
kind: Job
metadata:
  name: habitbot-paper-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: habitbot:latest
          imagePullPolicy: IfNotPresent
          workingDir: /habitbot
          command: ["/bin/sh", "-c"]
          args:
            - >-
              ./habitbot experiment merge --out /results/paper
              /results/paper-shards/shard-0 /results/paper-shards/shard-1
              /results/paper-shards/shard-2 /results/paper-shards/shard-3
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: habitbot-results }

# A hexcal run of 10^6 trials as a Kubernetes Indexed Job of 8 shards.
# The image holds the hexcal binary; /run is a volume every pod writes its shard into.
# When the Job has completed: hexcal merge /run/shard-* --out /run/merged
apiVersion: batch/v1
kind: Job
metadata:
  name: hexcal
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: hexcal
          image: hexcal:latest
          # --shard k8s takes k from JOB_COMPLETION_INDEX and n from HEXCAL_SHARD_COUNT.
          command: ["hexcal", "simulate", "--trials", "1000000", "--seed", "1",
                    "--shard", "k8s", "--out", "/run/shard-{k}"]
          env:
            - name: HEXCAL_SHARD_COUNT
              value: "8"          # the Job's completions
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: run
              mountPath: /run
      volumes:
        - name: run
          persistentVolumeClaim:
            claimName: hexcal-run

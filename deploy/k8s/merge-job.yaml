# Kubernetes Job: merge the shards of comanip-simulate (simulate-job.yaml)
# into one dataset, /data/dataset on the volume `comanip-data`. Apply it once
# `kubectl wait --for=condition=complete job/comanip-simulate` has returned.
apiVersion: batch/v1
kind: Job
metadata:
  name: comanip-merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: comanip:latest
          # `merge` checks that every shard of the run is there, once.
          command: ["/bin/sh", "-c", "exec comanip merge --force --out /data/dataset /data/shards/shard-*"]
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: comanip-data

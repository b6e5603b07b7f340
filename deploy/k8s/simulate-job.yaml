# Kubernetes Indexed Job: one pod per shard of a `comanip simulate` run.
#
#   kubectl apply -f deploy/k8s/simulate-job.yaml
#   kubectl wait --for=condition=complete --timeout=2h job/comanip-simulate
#   kubectl apply -f deploy/k8s/merge-job.yaml
#
# (deploy/k8s/run.sh does the three.) Every pod gets its index in the
# environment variable JOB_COMPLETION_INDEX (0 .. completions-1), which
# deploy/run-shard.sh turns into `--shard INDEX/SHARDS`. Keep SHARDS equal to
# `completions`. The shards land in /data/shards/shard-<index> on the
# ReadWriteMany volume `comanip-data` (a PersistentVolumeClaim of your
# cluster's); the image is built with deploy/Dockerfile.
apiVersion: batch/v1
kind: Job
metadata:
  name: comanip-simulate
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # Retries of a failed pod (a retried index finds a complete shard and
  # exits 0, or writes it again: simulate writes to a temporary folder and
  # renames it into place, and removes the folders of dead runs).
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: simulate
          image: comanip:latest
          command: ["/usr/local/share/comanip/deploy/run-shard.sh"]
          env:
            - name: SHARDS
              value: "4"
            - name: OUT
              value: /data/shards
            # - name: STUDY
            #   value: /usr/local/share/comanip/scenarios/studies/quick.toml
            # - name: TRIALS
            #   value: "150"
            - name: JOBS
              value: "2"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: comanip-data

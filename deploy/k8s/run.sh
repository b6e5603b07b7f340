#!/usr/bin/env bash
# Run a sharded simulation on Kubernetes: the Indexed Job, a wait for it to
# complete, then the merge job. Needs kubectl pointed at the cluster, the
# image comanip:latest (deploy/Dockerfile) and the claim comanip-data.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
kubectl apply -f "$here/simulate-job.yaml"
kubectl wait --for=condition=complete --timeout="${TIMEOUT:-2h}" job/comanip-simulate
kubectl apply -f "$here/merge-job.yaml"
kubectl wait --for=condition=complete --timeout="${TIMEOUT:-2h}" job/comanip-merge

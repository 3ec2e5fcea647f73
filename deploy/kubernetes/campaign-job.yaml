# A roost campaign as a Kubernetes Indexed Job: pod k runs shard k of N (the index arrives in
# JOB_COMPLETION_INDEX, which `roost campaign --shards N` reads), writing to a shared volume;
# afterwards `roost campaign merge --runs RUNS --out /data/merged /data/shard-*` joins the
# shards into bytes equal to a local run. The image is any with the roost Debian package
# (cpack -G DEB) installed; this repository has no container engine, so tests/campaign_test.sh
# checks the contract by starting N processes with JOB_COMPLETION_INDEX set and merging.
apiVersion: batch/v1
kind: Job
metadata:
  name: roost-campaign
spec:
  completionMode: Indexed
  completions: 4          # = N, the --shards value below
  parallelism: 4
  backoffLimit: 0         # a shard that fails is looked at, not retried into different timings
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: roost:latest
          workingDir: /usr/share/roost
          command: ["/bin/sh", "-c"]
          # Exit 1 means "ran, found failures" (they are in outcomes.jsonl): not a pod failure.
          args:
            - >-
              roost campaign config/campaigns/default.yaml --shards 4 --jobs 1
              --out /data/shard-$JOB_COMPLETION_INDEX || [ $? -eq 1 ]
          resources:
            requests: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: roost-campaign}

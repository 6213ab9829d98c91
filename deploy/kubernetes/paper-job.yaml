# The paper's protocol (configs/paper.toml) as a Kubernetes Indexed Job: pod k (0-based) runs
# shard k+1 of 8 (`glance experiment --shard K/N`) into its own folder on a shared volume.
#
#   docker build -t <registry>/glance:latest . && docker push <registry>/glance:latest
#   kubectl apply -f deploy/kubernetes/experiments-pvc.yaml
#   kubectl apply -f deploy/kubernetes/paper-job.yaml
#   kubectl wait --for=condition=complete --timeout=4h job/glance-paper
#   kubectl apply -f deploy/kubernetes/merge-job.yaml      # Table I, the study, report.md
#
# To change the number of shards, change completions, parallelism and SHARDS together. A pod
# that is evicted restarts its shard where it stopped (finished trials are kept on the volume).
apiVersion: batch/v1
kind: Job
metadata:
  name: glance-paper
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: glance:latest
          env:
            - name: SHARDS
              value: "8"
          command: ["sh", "-c"]
          args:
            - >-
              k=$((JOB_COMPLETION_INDEX + 1));
              exec glance experiment /opt/glance/configs/paper.toml
              --shard "$k/$SHARDS" --lanes 2 --instance "paper-$k"
              --out "/experiments/paper/shard-$k"
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: experiments, mountPath: /experiments}
            - {name: shm, mountPath: /dev/shm}
      volumes:
        - name: experiments
          persistentVolumeClaim: {claimName: glance-experiments}
        # iceoryx2's shared memory: the container runtime's default 64 MiB is too small.
        - name: shm
          emptyDir: {medium: Memory, sizeLimit: 1Gi}

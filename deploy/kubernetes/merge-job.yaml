# Merges the shards of deploy/kubernetes/paper-job.yaml into /experiments/paper/merged (Table I,
# the attempts-to-10-grasps study, report.md); names the trials no shard has finished.
apiVersion: batch/v1
kind: Job
metadata:
  name: glance-paper-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: glance:latest
          command: ["sh", "-c"]
          args:
            - exec glance experiment merge /experiments/paper/merged /experiments/paper/shard-*
          volumeMounts:
            - {name: experiments, mountPath: /experiments}
      volumes:
        - name: experiments
          persistentVolumeClaim: {claimName: glance-experiments}

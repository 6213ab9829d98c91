# The volume every shard writes its folder to and the merge reads them from: it must be
# mountable by many pods at once (ReadWriteMany, e.g. NFS or CephFS).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: glance-experiments
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 20Gi

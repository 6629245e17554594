# One bake as one Kubernetes Job, for clusters that schedule bakes themselves (the Kubernetes
# counterpart of `radiosity serve --executor slurm`). Copy it per bake and set the name, the
# scene and the output folder; the scene lives on a shared volume (here the claim radiosity-scenes).
#   sed 's/radiosity-bake-example/radiosity-bake-office-2/; s#SCENE_PATH#office/office.glb#; s#OUT_PATH#bakes/office-2#' \
#     deploy/kubernetes/bake-job.yaml | kubectl apply -f -
# backoffLimit: retries after a failed pod (a node lost, an eviction); activeDeadlineSeconds: the
# bake's wall-time limit; ttlSecondsAfterFinished: the Job is removed a day after it ends (its
# outputs stay on the volume).
apiVersion: batch/v1
kind: Job
metadata:
  name: radiosity-bake-example
  labels:
    app.kubernetes.io/name: radiosity
    app.kubernetes.io/component: bake
spec:
  backoffLimit: 2
  activeDeadlineSeconds: 14400
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: radiosity
        app.kubernetes.io/component: bake
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: bake
          image: registry.example.invalid/radiosity:0.1.0
          args: ["bake", "/scenes/SCENE_PATH", "--out", "/scenes/OUT_PATH", "--threads", "0"]
          resources:
            requests:
              cpu: "8"
              memory: 8Gi
            limits:
              memory: 16Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: scenes
              mountPath: /scenes
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: scenes
          persistentVolumeClaim:
            claimName: radiosity-scenes
        - name: tmp
          emptyDir: {}

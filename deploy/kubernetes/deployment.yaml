# radiosity serve: one replica (the job database is SQLite on the volume: one writer), replaced
# with Recreate so two servers never share it. Jobs that were running when a pod stopped are
# queued again by the next one. Create the token first:
#   kubectl create secret generic radiosity-token --from-literal=token="$(head -c 32 /dev/urandom | base64)"
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: radiosity-data
  labels:
    app.kubernetes.io/name: radiosity
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 100Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: radiosity
  labels:
    app.kubernetes.io/name: radiosity
    app.kubernetes.io/component: server
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: radiosity
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: radiosity
        app.kubernetes.io/component: server
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      terminationGracePeriodSeconds: 30
      containers:
        - name: radiosity
          image: registry.example.invalid/radiosity:0.1.0
          args:
            - serve
            - --data=/var/lib/radiosity
            - --listen=0.0.0.0:8080
            - --token-file=/etc/radiosity/token
            - --workers=2
            - --job-memory-limit=12GiB
          ports:
            - name: http
              containerPort: 8080
          readinessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 5
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 20
            failureThreshold: 6
          resources:
            requests:
              cpu: "2"
              memory: 4Gi
            limits:
              memory: 16Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /var/lib/radiosity
            - name: token
              mountPath: /etc/radiosity
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: radiosity-data
        - name: token
          secret:
            secretName: radiosity-token
            items:
              - key: token
                path: token
        - name: tmp
          emptyDir: {}

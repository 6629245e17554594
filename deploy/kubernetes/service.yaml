# The endpoint inside the cluster: http://radiosity:8080 (put an Ingress with TLS in front for users).
apiVersion: v1
kind: Service
metadata:
  name: radiosity
  labels:
    app.kubernetes.io/name: radiosity
spec:
  selector:
    app.kubernetes.io/name: radiosity
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 8080
      targetPort: http

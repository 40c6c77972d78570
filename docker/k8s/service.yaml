# The Service in front of the quadpatch Deployment (deployment.yaml): only ready pods get traffic.
apiVersion: v1
kind: Service
metadata:
  name: quadpatch
  labels: {app: quadpatch}
spec:
  selector: {app: quadpatch}
  ports:
    - {name: http, port: 80, targetPort: http}

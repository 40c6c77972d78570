# quadpatch on Kubernetes: a Deployment of stateless replicas and a Service that spreads
# traffic over the ready ones. The container flags are those of docker/Dockerfile and
# tests/deploy/run.sh; the readiness probe is what nginx's passive checks stand in for there.
#   kubectl apply -f docker/k8s/   (deployment.yaml and service.yaml)
apiVersion: apps/v1
kind: Deployment
metadata:
  name: quadpatch
  labels: {app: quadpatch}
spec:
  replicas: 3
  selector:
    matchLabels: {app: quadpatch}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app: quadpatch}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      terminationGracePeriodSeconds: 15
      containers:
        - name: quadpatch-server
          image: quadpatch:latest
          imagePullPolicy: IfNotPresent
          args: []  # the image ENTRYPOINT carries the flags
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: SPDLOG_LEVEL, value: info}
          readinessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          resources:
            requests: {cpu: 500m, memory: 128Mi}
            limits: {cpu: "2", memory: 1Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}

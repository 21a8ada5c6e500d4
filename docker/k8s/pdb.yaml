# Voluntary disruptions (a node drain, a cluster upgrade) take at most one replica at a time:
# the others keep answering while it drains (preStop sleep, then the server's own drain).
# Crashes are not voluntary: a killed replica is restarted by the kubelet (restartPolicy
# Always, the livenessProbe on /v1/health) and left out of the Service until /v1/ready passes.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: lightcast
  labels:
    app.kubernetes.io/name: lightcast
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: lightcast

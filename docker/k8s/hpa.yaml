# Scale on CPU: a render keeps its threads busy, so CPU tracks load. Utilization is of the
# request (2 CPUs): 70% leaves headroom for a burst while new pods start.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: lightcast
  labels:
    app.kubernetes.io/name: lightcast
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: lightcast
  minReplicas: 3
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300  # renders are bursty: do not drop pods between bursts

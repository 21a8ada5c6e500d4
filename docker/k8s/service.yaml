apiVersion: v1
kind: Service
metadata:
  name: lightcast
  labels:
    app.kubernetes.io/name: lightcast
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: lightcast
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP

# lightcast replicas. Stateless: any replica answers any request; scale with the HPA below.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: lightcast
  labels:
    app.kubernetes.io/name: lightcast
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: lightcast
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: lightcast
    spec:
      # > preStop sleep (5 s) + the server's drain timeout (25 s): the kubelet sends SIGKILL
      # only after this, so in-flight renders finish.
      terminationGracePeriodSeconds: 40
      # The Service is named lightcast: with service links Kubernetes would inject
      # LIGHTCAST_PORT=tcp://... and LIGHTCAST_SERVICE_HOST, which the server refuses (it rejects
      # unknown or malformed LIGHTCAST_* settings) -- a crash loop.
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: lightcast
          image: lightcast:latest  # build with docker/Dockerfile and push to your registry
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          env:
            - name: LIGHTCAST_PORT
              value: "8080"
            - name: LIGHTCAST_DEADLINE_MS
              value: "60000"
            - name: LIGHTCAST_DRAIN_TIMEOUT_MS
              value: "25000"
            - name: LIGHTCAST_MAX_BODY_BYTES
              value: "268435456"
            # What one request may take (413 beyond it), and all bodies held at once: with two
            # workers they fit limits.memory (README, Memory budget).
            - name: LIGHTCAST_MAX_REQUEST_MEMORY
              value: "1536M"
            - name: LIGHTCAST_MAX_BODY_MEMORY
              value: "512M"
            # Stored geometry and what is cached from it (POST /v1/meshes), in the same budget.
            - name: LIGHTCAST_STORE_BYTES
              value: "256M"
            # No LIGHTCAST_WORKERS / LIGHTCAST_RENDER_THREADS: the server reads the cgroup CPU
            # quota that limits.cpu sets (2 -> 2 threads), not the node's core count.
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi  # 2 workers x max-request-memory 1.5 GiB + max-body-memory 512 MiB + store 256 MiB + ~140 MiB
          readinessProbe:
            httpGet:
              path: /v1/ready
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /v1/health
              port: http
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3  # /v1/health is answered off the render path
            failureThreshold: 3
          lifecycle:
            preStop:
              # The endpoints controller and every kube-proxy need a few seconds to stop sending
              # new connections here; SIGTERM (and the server's drain) comes after this sleep.
              # `sleep` is coreutils', in every Debian image (an exec hook: no shell needed).
              exec:
                command: ["/bin/sleep", "5"]
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir: {}

# The compose stack's load balancer: Debian's nginx on the same base as the server image, so the
# stack builds without any registry but Debian's. docker/nginx.conf is mounted by compose.yaml.
FROM debian:bookworm-slim
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends nginx-light \
 && rm -rf /var/lib/apt/lists/* /etc/nginx/sites-enabled/*
COPY nginx.conf /etc/nginx/nginx.conf
EXPOSE 8080
# SIGQUIT: nginx's graceful stop (finish requests in flight); SIGTERM would drop them.
STOPSIGNAL SIGQUIT
CMD ["nginx", "-g", "daemon off; error_log stderr;"]

# nginx + three quadpatch-server replicas: the topology tests/deploy/run.sh runs on loopback
# ports. From the repository root:
#   docker compose -f docker/compose.yaml up --build
#   curl -s localhost:8080/v1/quadrangulate -H 'Content-Type: application/json' -d '{"sides":[3,5,2,4]}'
# The replicas keep the image's ENTRYPOINT flags (--host 0.0.0.0 --port 8080
# --static-dir /srv/quadpatch/web); nginx uses docker/nginx.conf unchanged.

x-replica: &replica
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: quadpatch:latest
  restart: unless-stopped
  read_only: true
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  environment:
    SPDLOG_LEVEL: info

services:
  quadpatch-1:
    <<: *replica
  quadpatch-2:
    <<: *replica
  quadpatch-3:
    <<: *replica
  nginx:
    image: nginx:1.22
    ports: ["8080:8080"]
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    depends_on:
      quadpatch-1: {condition: service_healthy}
      quadpatch-2: {condition: service_healthy}
      quadpatch-3: {condition: service_healthy}
    restart: unless-stopped

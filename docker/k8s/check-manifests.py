#!/usr/bin/python3
"""Checks docker/k8s/*.yaml against the Kubernetes API schema, then against what lightcast needs.

No kubeconform/kubeval in Debian 12, and kubectl validates only against a live API server. Debian's
python3-kubernetes (22.6, Kubernetes 1.22) carries the API's schema as its model classes: each has
`openapi_types` (field -> type) and `attribute_map` (field -> JSON name), and its setters reject a
missing required field. Every document is walked against its kind's model: an unknown field, a
value of the wrong type or a missing required field is an error naming its path.
autoscaling/v2 (GA in 1.23) is checked against the 1.22 client's autoscaling/v2beta2 model, which
has the same fields.

Then lightcast's own rules: probes on /v1/ready and /v1/health, CPU and memory requests and
limits, a preStop sleep, terminationGracePeriodSeconds longer than sleep + drain timeout, the
Service selecting the pods and targeting a named container port, the HPA scaling the Deployment
on CPU, a PodDisruptionBudget over the Deployment's pods that leaves a drain some replica, and
no restartPolicy other than Always (a killed replica comes back by itself).

    /usr/bin/python3 docker/k8s/check-manifests.py [files...]   (default: docker/k8s/*.yaml)
"""

import datetime
import glob
import os
import re
import sys

import yaml
from kubernetes import client

MODELS = {
    ("apps/v1", "Deployment"): client.V1Deployment,
    ("v1", "Service"): client.V1Service,
    ("autoscaling/v2", "HorizontalPodAutoscaler"): client.V2beta2HorizontalPodAutoscaler,
    ("autoscaling/v1", "HorizontalPodAutoscaler"): client.V1HorizontalPodAutoscaler,
    ("policy/v1", "PodDisruptionBudget"): client.V1PodDisruptionBudget,
}

errors = []


def error(path, message):
    errors.append(f"{path}: {message}")


def check_type(value, type_name, path):
    """Returns the model value for `value` of OpenAPI type `type_name`, recording errors."""
    if value is None:
        return None
    m = re.fullmatch(r"list\[(.+)\]", type_name)
    if m:
        if not isinstance(value, list):
            error(path, f"expected a list, got {type(value).__name__}")
            return None
        return [check_type(v, m.group(1), f"{path}/{i}") for i, v in enumerate(value)]
    m = re.fullmatch(r"dict\(str, (.+)\)", type_name)
    if m:
        if not isinstance(value, dict):
            error(path, f"expected a map, got {type(value).__name__}")
            return None
        inner = m.group(1)
        if re.search(r"/(requests|limits)$", path):
            inner = "quantity"  # resource quantities: "500m", "2", or a plain number
        return {k: check_type(v, inner, f"{path}/{k}") for k, v in value.items()}
    if type_name == "quantity":
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            error(path, f"expected a quantity, got {type(value).__name__}")
        return str(value)
    scalars = {"str": (str,), "int": (int,), "bool": (bool,), "float": (int, float)}
    if type_name in scalars:
        ok = isinstance(value, scalars[type_name]) and not (
            type_name != "bool" and isinstance(value, bool))
        if not ok:
            error(path, f"expected {type_name}, got {type(value).__name__} {value!r}")
        return value
    if type_name == "object":  # IntOrString, RawExtension: anything
        return value
    if type_name == "datetime":
        if not isinstance(value, (str, datetime.datetime)):
            error(path, "expected a date-time")
        return value
    model = getattr(client, type_name, None)
    if model is None:
        error(path, f"unknown schema type {type_name}")
        return None
    return check_model(value, model, path)


def check_model(value, model, path):
    if not isinstance(value, dict):
        error(path, f"expected an object ({model.__name__}), got {type(value).__name__}")
        return None
    by_json_name = {json: attr for attr, json in model.attribute_map.items()}
    kwargs = {}
    for key, child in value.items():
        attr = by_json_name.get(key)
        if attr is None:
            error(f"{path}/{key}", f"unknown field of {model.__name__}")
            continue
        kwargs[attr] = check_type(child, model.openapi_types[attr], f"{path}/{key}")
    try:
        return model(**kwargs)  # the setters raise on a missing required field
    except (ValueError, TypeError) as e:
        error(path, f"{model.__name__}: {e}")
        return None


def env_value(container, name):
    for e in container.get("env") or []:
        if e.get("name") == name:
            return e.get("value")
    return None


def check_deployment(doc, where):
    spec = doc.get("spec", {})
    pod = spec.get("template", {}).get("spec", {})
    labels = spec.get("template", {}).get("metadata", {}).get("labels", {})
    selector = spec.get("selector", {}).get("matchLabels", {})
    if not selector or any(labels.get(k) != v for k, v in selector.items()):
        error(where, "spec.selector.matchLabels does not select the pod template's labels")
    containers = pod.get("containers") or []
    for i, c in enumerate(containers):
        p = f"{where}/spec/template/spec/containers/{i}"
        ready = (c.get("readinessProbe") or {}).get("httpGet", {}).get("path")
        live = (c.get("livenessProbe") or {}).get("httpGet", {}).get("path")
        if ready != "/v1/ready":
            error(p, f"readinessProbe must GET /v1/ready, has {ready!r}")
        if live != "/v1/health":
            error(p, f"livenessProbe must GET /v1/health, has {live!r}")
        resources = c.get("resources") or {}
        for kind in ("requests", "limits"):
            for res in ("cpu", "memory"):
                if res not in (resources.get(kind) or {}):
                    error(p, f"resources.{kind}.{res} missing")
        if env_value(c, "LIGHTCAST_WORKERS") or env_value(c, "LIGHTCAST_RENDER_THREADS"):
            error(p, "thread counts are set by hand: the server should follow the CPU limit")
        drain_ms = int(env_value(c, "LIGHTCAST_DRAIN_TIMEOUT_MS") or 25000)
        command = ((c.get("lifecycle") or {}).get("preStop") or {}).get("exec", {}).get("command")
        sleep_s = 0
        if command and os.path.basename(command[0]) == "sleep" and len(command) == 2:
            sleep_s = float(command[1])
        else:
            error(p, "lifecycle.preStop must be an exec of sleep N (endpoints update first)")
        grace = pod.get("terminationGracePeriodSeconds", 30)
        if not grace > sleep_s + drain_ms / 1000:
            error(f"{where}/spec/template/spec/terminationGracePeriodSeconds",
                  f"{grace} s is not longer than preStop {sleep_s} s + drain {drain_ms / 1000} s")
    if pod.get("restartPolicy", "Always") != "Always":
        error(f"{where}/spec/template/spec/restartPolicy",
              "must be Always: a killed replica must come back by itself")
    if pod.get("enableServiceLinks", True) is not False:
        error(f"{where}/spec/template/spec/enableServiceLinks",
              "must be false: a Service named lightcast would inject LIGHTCAST_PORT=tcp://..., "
              "which the server refuses")
    return labels, {port.get("name") for c in containers for port in c.get("ports") or []}


def main(paths):
    docs = []
    for path in paths:
        with open(path) as f:
            try:
                loaded = list(yaml.safe_load_all(f))
            except yaml.YAMLError as e:
                error(path, f"not YAML: {e}")
                continue
        for n, doc in enumerate(d for d in loaded if d is not None):
            where = f"{os.path.basename(path)}#{n}"
            if not isinstance(doc, dict):
                error(where, "a document must be an object")
                continue
            model = MODELS.get((doc.get("apiVersion"), doc.get("kind")))
            if model is None:
                error(where, f"unchecked kind {doc.get('apiVersion')}/{doc.get('kind')}")
                continue
            check_model(doc, model, where)
            docs.append((where, doc))

    if errors:  # the rules below read the documents' structure: only once it is valid
        for e in errors:
            print(f"check-manifests: {e}", file=sys.stderr)
        print(f"check-manifests: schema errors ({len(errors)}); lightcast's rules not checked")
        return 1

    deployments = {d["metadata"]["name"]: (w, d) for w, d in docs
                   if d.get("kind") == "Deployment" and "name" in d.get("metadata", {})}
    pods = {name: check_deployment(d, w) for name, (w, d) in deployments.items()}
    if not deployments:
        error("manifests", "no Deployment")
    for where, doc in docs:
        spec = doc.get("spec", {})
        if doc.get("kind") == "Service":
            selector = spec.get("selector") or {}
            matched = [name for name, (labels, _) in pods.items()
                       if selector and all(labels.get(k) == v for k, v in selector.items())]
            if not matched:
                error(where, "the Service's selector matches no Deployment's pods")
            for port in spec.get("ports") or []:
                target = port.get("targetPort")
                if isinstance(target, str) and not any(target in pods[m][1] for m in matched):
                    error(where, f"targetPort {target!r} is no container port of {matched}")
        if doc.get("kind") == "HorizontalPodAutoscaler":
            ref = spec.get("scaleTargetRef") or {}
            if ref.get("kind") != "Deployment" or ref.get("name") not in deployments:
                error(where, f"scaleTargetRef {ref} is not a Deployment here")
            metrics = spec.get("metrics") or []
            if not any((m.get("resource") or {}).get("name") == "cpu" for m in metrics) and \
                    "targetCPUUtilizationPercentage" not in spec:
                error(where, "the HPA does not scale on CPU")
            if spec.get("minReplicas", 1) > spec.get("maxReplicas", 0):
                error(where, "minReplicas > maxReplicas")

    budgets = [(w, d) for w, d in docs if d.get("kind") == "PodDisruptionBudget"]
    if not budgets:
        error("manifests", "no PodDisruptionBudget: a node drain could take every replica at once")
    for where, doc in budgets:
        spec = doc.get("spec", {})
        selector = (spec.get("selector") or {}).get("matchLabels") or {}
        matched = [name for name, (labels, _) in pods.items()
                   if selector and all(labels.get(k) == v for k, v in selector.items())]
        if not matched:
            error(where, "the PodDisruptionBudget's selector matches no Deployment's pods")
        for name in matched:
            replicas = deployments[name][1].get("spec", {}).get("replicas", 1)
            unavailable = spec.get("maxUnavailable")
            available = spec.get("minAvailable")
            if isinstance(unavailable, int) and not 0 < unavailable < replicas:
                error(where, f"maxUnavailable {unavailable} must be in [1, {replicas - 1}] for "
                      f"{replicas} replicas (0 blocks every drain, {replicas} allows an outage)")
            if isinstance(available, int) and not 0 < available < replicas:
                error(where, f"minAvailable {available} must be in [1, {replicas - 1}] for "
                      f"{replicas} replicas")
            if unavailable is None and available is None:
                error(where, "neither maxUnavailable nor minAvailable")

    for e in errors:
        print(f"check-manifests: {e}", file=sys.stderr)
    print(f"check-manifests: {len(docs)} documents in {len(paths)} files, {len(errors)} errors")
    return 1 if errors else 0


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    sys.exit(main(sys.argv[1:] or sorted(glob.glob(os.path.join(here, "*.yaml")))))

# A sweep as a Kubernetes Indexed Job: one pod per shard, JOB_COMPLETION_INDEX (0-based) is
# the shard, every pod writes its part with its manifest onto a shared volume, and
# `harness sweep merge` joins them afterwards:
#
#   kubectl apply -f deploy/sweep-indexed-job.yaml
#   kubectl wait --for=condition=complete job/harness-sweep --timeout=1h
#   harness sweep merge /sweep/part-*.csv --out sweep.csv   # where the volume is mounted
#
# NOT TESTED HERE: the project's tests run `harness sweep --slurm` on a real local Slurm, but
# no Kubernetes cluster. Adapt the image (one with the harness binary, the models/ folder and
# the packed FMU at target/fmu/FormationController.fmu), the sweep arguments (the same on
# every pod; `completions` and the M in --shard must agree) and the volume claim.
apiVersion: batch/v1
kind: Job
metadata:
  name: harness-sweep
spec:
  completionMode: Indexed
  completions: 4            # M, the number of shards
  parallelism: 4
  backoffLimit: 4           # a failed pod is retried; merge refuses incomplete parts anyway
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example/formation-cosim:latest   # yours
          workingDir: /project
          command: ["/bin/sh", "-c"]
          args:
            - |
              shard=$((JOB_COMPLETION_INDEX + 1))
              exec harness sweep models/scenarios/fig4_2_parallel_sub.toml \
                --seeds 1..21 --set K=-0.5,-1,-2 --jobs 1 --quiet \
                --shard "$shard/4" \
                --out "$(printf '/sweep/part-%04d-of-%04d.csv' "$shard" 4)"
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
          volumeMounts:
            - name: sweep
              mountPath: /sweep
      volumes:
        - name: sweep
          persistentVolumeClaim:
            claimName: harness-sweep   # ReadWriteMany, shared by the pods

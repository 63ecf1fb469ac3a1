# quadcurr export: the whole controller (observation, memory, actor, action → RPM) as ONNX or C.
defaults:
  - optional vehicle: null  # null: the vehicle the policy was trained on (its thrust curve goes into the export)
  - sim: default            # its control rate, for a policy whose header does not state one
  - _self_
  - override hydra/job_logging: disabled
  - override hydra/hydra_logging: disabled

policy: null                # policy.npz, a stage checkpoint .zip or a train run dir; null or crazyflie: the shipped
                            # real-Crazyflie one (cf21); paper: the paper's reproduction (cf2x)
observers: null             # {} or settings, as evaluate's observers=: export the policy with that motor
                            # correction after it (for a policy trained without task.action.observers)
format: c                   # c (quadcurr_policy.h/.c for the firmware) | onnx
out: runs/export/${now:%Y-%m-%d_%H-%M-%S-%f}_${format}
overwrite: false            # replace an earlier export at `out`
verify: true                # fly 10 000 random inputs through the export and the policy; stop on a mismatch
seed: 0                     # of those inputs
mcu_share: 0.75             # format=c with the ARM toolchain installed: refuse a step that takes more than this
                            # share of the firmware's 1 ms stabilizer tick on the emulated STM32F405

hydra:
  output_subdir: null
  run:
    dir: .

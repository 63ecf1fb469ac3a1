"""The exported C controller on the Crazyflie's own processor, emulated: cross-compiled for the
STM32F405's Cortex-M4F with the firmware's flags (hard float, newlib's libm) and run in QEMU's
``netduinoplus2`` machine, an STM32F405, fed through semihosting by ``mcu_harness.c``.

What it gives: the controller's RPMs on the MCU's instruction set and libm (against
``load_policy`` and the host build), and its cost there: flash and RAM, stack depth, and the
instructions per step counted by the emulator (``-icount``: one instruction per nanosecond of
emulated time, read with SysTick on the 168 MHz core clock and calibrated by a loop of known
length), turned into microseconds at 168 MHz. The toolchain is Debian's ``gcc-arm-none-eabi``,
``libnewlib-arm-none-eabi`` and ``qemu-system-arm``; without them nothing here runs.
"""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadcurr.errors import ExportError
from quadcurr.export.c_source import SOURCE_NAME

HERE = Path(__file__).resolve().parent
HARNESS, STARTUP, LINKER_SCRIPT = HERE / "mcu_harness.c", HERE / "mcu_startup.c", HERE / "mcu_stm32f405.ld"
# crazyflie-firmware's Makefile: PROCESSOR and the release build's ARCH_CFLAGS (-Os, no errno)
FIRMWARE_FLAGS = ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-fno-math-errno", "-Os")
STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-ffunction-sections", "-fdata-sections")
CORE_HZ = 168e6  # the STM32F405's core clock on a Crazyflie 2.x
STABILIZER_PERIOD_US = 1000.0  # the firmware's stabilizer loop runs at 1 kHz; the policy's step falls inside one tick
# Cortex-M4 cycles per instruction in the policy's inner loop (Cortex-M4 TRM: VLDR 2, VMLA.F32 3, a
# taken branch 2–4, ALU 1; ART flash prefetch hides most wait states): ≈ 2, so ×2 is the estimate
CYCLES_PER_INSTRUCTION = 2.0
PACKAGES = "gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"
OP_END, OP_RESET, OP_STEP, OP_CONVERT, OP_FORCE = 0, 1, 2, 3, 4
CALIBRATION_INSTRUCTIONS = 2 * 50_000  # mcu_harness.c's loop: 50 000 iterations of subs + bne
STEP_ANSWER = struct.Struct("<8f2I")  # 4 RPMs, 4 thrusts (quadcurr_policy_thrust), SysTick ticks, stack bytes


@dataclass(frozen=True)
class Toolchain:
    """The cross compiler, its binutils and the emulator, found on the PATH."""

    gcc: str
    size: str
    readelf: str
    qemu: str

    @classmethod
    def find(cls) -> Toolchain | None:
        tools = [
            shutil.which(name) for name in ("arm-none-eabi-gcc", "arm-none-eabi-size", "arm-none-eabi-readelf", "qemu-system-arm")
        ]
        return None if None in tools else cls(*tools)  # type: ignore[arg-type]

    @classmethod
    def required(cls) -> Toolchain:
        found = cls.find()
        if found is None:
            raise ExportError(f"the MCU toolchain is missing: apt-get install {PACKAGES}")
        return found


@dataclass(frozen=True)
class McuBuild:
    """The emulator image and the controller's own object (what its flash and RAM are read from)."""

    elf: Path
    policy_object: Path
    stack_usage: dict[str, int]  # bytes of stack per function of the controller, from -fstack-usage


def build_image(
    export_dir: Path,
    work: Path,
    toolchain: Toolchain,
    convert_source: Path | None = None,
    flags: tuple[str, ...] = FIRMWARE_FLAGS,
) -> McuBuild:
    """Compile the export in ``export_dir`` (and, given ``convert_source``, the Crazyflie app's
    conversions) with ``flags`` into an image for the emulated STM32F405 in ``work``."""
    work, export_dir = work.resolve(), export_dir.resolve()
    work.mkdir(parents=True, exist_ok=True)
    policy_object = work / "quadcurr_policy.o"
    objects = [policy_object]
    _gcc(toolchain, [*flags, *STRICT_FLAGS, "-fstack-usage", "-c", str(export_dir / SOURCE_NAME), "-o", str(policy_object)])
    harness_defines = []
    if convert_source is not None:
        objects.append(work / "quadcurr_convert.o")
        _gcc(toolchain, [*flags, *STRICT_FLAGS, "-c", str(convert_source), "-o", str(objects[-1])])
        harness_defines = ["-DQUADCURR_CONVERT", f"-I{convert_source.parent}"]
    for source in (HARNESS, STARTUP):
        objects.append(work / f"{source.stem}.o")
        _gcc(toolchain, [*flags, *STRICT_FLAGS, *harness_defines, f"-I{export_dir}", "-c", str(source), "-o", str(objects[-1])])
    elf = work / "quadcurr_mcu.elf"
    link = [*flags, "--specs=rdimon.specs", "-nostartfiles", "-T", str(LINKER_SCRIPT), "-Wl,--gc-sections"]
    _gcc(toolchain, [*link, *map(str, objects), "-lm", "-o", str(elf)])
    return McuBuild(elf, policy_object, _stack_usage(work / "quadcurr_policy.su"))


def _gcc(toolchain: Toolchain, args: list[str]) -> None:
    result = subprocess.run([toolchain.gcc, *args], capture_output=True, text=True, check=False)
    if result.returncode != 0:
        lines = result.stderr.strip().splitlines() or ["(no output)"]
        raise ExportError(f"arm-none-eabi-gcc failed: {next((line for line in lines if 'error' in line), lines[0])}")


def _stack_usage(path: Path) -> dict[str, int]:
    """``file:line:col:function  bytes  kind`` lines of gcc's -fstack-usage."""
    usage = {}
    for line in path.read_text().splitlines():
        location, size, _kind = line.split("\t")
        usage[location.rsplit(":", 1)[-1]] = int(size)
    return usage


def hard_float(toolchain: Toolchain, elf: Path) -> bool:
    """Whether the image passes floats in FPU registers (the firmware's ABI, ``-mfloat-abi=hard``)."""
    attributes = subprocess.run([toolchain.readelf, "-A", str(elf)], capture_output=True, text=True, check=True).stdout
    return bool(re.search(r"Tag_ABI_VFP_args:\s*VFP registers", attributes))


@dataclass
class Program:
    """What the emulated MCU is asked, in order: resets, policy steps, conversions."""

    records: bytearray = field(default_factory=bytearray)
    answering: list[int] = field(default_factory=list)  # the operations that answer, in order

    def count(self, op: int) -> int:
        return self.answering.count(op)

    def reset(self) -> None:
        self.records += struct.pack("<i", OP_RESET)

    def step(self, state: np.ndarray, target: np.ndarray) -> None:
        self._add(OP_STEP, np.concatenate([state, target]))

    def convert(self, quaternion_xyzw: np.ndarray, position: np.ndarray, velocity: np.ndarray, gyro_deg_s: np.ndarray) -> None:
        self._add(OP_CONVERT, np.concatenate([quaternion_xyzw, position, velocity, gyro_deg_s]))

    def force(self, thrust: float, thrust_max: float) -> None:
        self._add(OP_FORCE, np.array([thrust, thrust_max]))

    def _add(self, op: int, inputs: np.ndarray) -> None:
        self.records += struct.pack("<i", op) + inputs.astype("<f4").tobytes()
        self.answering.append(op)


@dataclass
class McuAnswers:
    """The MCU's answers to a :class:`Program`, in its order per kind."""

    rpm: np.ndarray  # (steps, 4), float32 as the MCU computed them
    thrust: np.ndarray  # (steps, 4), quadcurr_policy_thrust of each RPM
    instructions: np.ndarray  # (steps,), per policy step
    stack_bytes: np.ndarray  # (steps,), the deepest stack a step used below its caller
    states: np.ndarray  # (conversions, 12)
    forces: np.ndarray  # (forces,)
    memory_bytes: int  # sizeof(quadcurr_policy_state_t), the memory the caller keeps


def run_program(toolchain: Toolchain, build: McuBuild, program: Program, work: Path, timeout_s: float = 300.0) -> McuAnswers:
    """Run ``program`` on the emulated STM32F405 (deterministic instruction counting)."""
    (work / "mcu_in.bin").write_bytes(bytes(program.records) + struct.pack("<i", OP_END))
    (work / "mcu_out.bin").unlink(missing_ok=True)
    command = [toolchain.qemu, "-M", "netduinoplus2", "-nographic", "-monitor", "none", "-serial", "none"]
    command += ["-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel", str(build.elf.resolve())]
    result = subprocess.run(command, cwd=work, capture_output=True, text=True, timeout=timeout_s, check=False)
    if result.returncode != 0:
        raise ExportError(f"the emulated MCU stopped with status {result.returncode} {result.stderr.strip()[:200]}")
    return _answers(program, (work / "mcu_out.bin").read_bytes())


def _answers(program: Program, data: bytes) -> McuAnswers:
    overhead, calibration, memory_bytes = struct.unpack_from("<3I", data)
    instructions_per_tick = CALIBRATION_INSTRUCTIONS / calibration
    offset = 12
    steps = np.zeros((program.count(OP_STEP), 10))
    states, forces = np.zeros((program.count(OP_CONVERT), 12)), np.zeros(program.count(OP_FORCE))
    counts = {OP_STEP: 0, OP_CONVERT: 0, OP_FORCE: 0}
    for op in program.answering:
        k = counts[op]
        if op == OP_STEP:
            steps[k] = STEP_ANSWER.unpack_from(data, offset)
            offset += STEP_ANSWER.size
        elif op == OP_CONVERT:
            states[k] = np.frombuffer(data, "<f4", 12, offset)
            offset += 48
        else:
            forces[k] = np.frombuffer(data, "<f4", 1, offset)[0]
            offset += 4
        counts[op] += 1
    if offset != len(data):
        raise ExportError(f"the emulated MCU answered {len(data)} bytes, expected {offset}")
    instructions = np.round((steps[:, 8] - overhead) * instructions_per_tick)
    return McuAnswers(steps[:, :4], steps[:, 4:8], instructions, steps[:, 9], states, forces, memory_bytes)


def cost(toolchain: Toolchain, build: McuBuild, answers: McuAnswers) -> dict[str, float | int]:
    """The controller's cost on the STM32F405: flash and RAM of its object, the caller's memory
    struct, its stack (gcc's per-function figure and the measured depth, libm included), and
    instructions per step turned into microseconds at 168 MHz and a share of the 1 ms tick."""
    sizes = subprocess.run([toolchain.size, str(build.policy_object)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(v) for v in sizes.splitlines()[1].split()[:3])
    worst = float(answers.instructions.max())
    step_us = worst * CYCLES_PER_INSTRUCTION / CORE_HZ * 1e6
    return {
        "flash_bytes": text + data,
        "ram_bytes": data + bss,
        "memory_struct_bytes": answers.memory_bytes,
        "stack_bytes_step_frame": build.stack_usage.get("quadcurr_policy_step", -1),
        "stack_bytes_measured": int(answers.stack_bytes.max()),
        "instructions_per_step_mean": float(answers.instructions.mean()),
        "instructions_per_step_max": worst,
        "cycles_per_instruction_assumed": CYCLES_PER_INSTRUCTION,
        "step_us_at_168mhz": round(step_us, 1),
        "stabilizer_period_share": round(step_us / STABILIZER_PERIOD_US, 3),
        "steps_measured": len(answers.instructions),
    }

// Where a tick's instructions go, on the Cortex-M3: a shadow of
// Firmware::tick() built from the same public core components, with a
// bracket around each stage. Diagnostic only (the real cost is measured on
// Firmware::tick() itself by the scenario runner); it exists so that an
// over-budget tick can be traced to the function that costs it.
#ifndef MEESO_TARGET_PARTS_BENCH_H
#define MEESO_TARGET_PARTS_BENCH_H

namespace parts_bench {

// Runs a locked 1 Hz SQUARE, SINE and DELAY stretch and prints one line per
// stage: "part <stage> max=N mean=M". Does nothing unless instructions can be
// counted (the QEMU build).
void run();

}  // namespace parts_bench

#endif  // MEESO_TARGET_PARTS_BENCH_H

//! The Oscillator FMU binary (binaries/<platform>/Oscillator.so).
model_description::export_fmi2!(fmu_oscillator::Oscillator);

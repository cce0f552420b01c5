//! The RlvControl FMU binary (binaries/<platform>/RlvControl.so): nothing but the exports.
model_description::export_fmi2!(fmu_control::RlvControl);

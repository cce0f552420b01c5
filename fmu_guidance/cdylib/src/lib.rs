//! The RlvGuidance FMU binary (binaries/<platform>/RlvGuidance.so): nothing but the exports.
model_description::export_fmi2!(fmu_guidance::RlvGuidance);

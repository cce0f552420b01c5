//! The RlvPlant FMU binary (binaries/<platform>/RlvPlant.so): nothing but the exports.
model_description::export_fmi2!(fmu_plant::RlvPlant);

//! SuspensionController FMU: the model lives in `suspension_models::controller`, the FMI plumbing in `fmu_template`.
fmu_template::export_fmu!(suspension_models::controller::Controller);

//! placeholder
use serde::Serialize;
use crate::kinematics::Linkage;
use crate::sim::error::SimError;
/// Verify settings.
#[derive(Debug, Clone, Default)]
pub struct VerifyConfig;
/// Verify report.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyReport;
/// Verify.
pub fn verify(_l: &Linkage, _c: &VerifyConfig) -> Result<VerifyReport, SimError> { Ok(VerifyReport) }

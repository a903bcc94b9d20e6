pub mod import;
pub mod master;
pub mod scenario;
pub mod verify;
pub mod report;
pub mod sweep;

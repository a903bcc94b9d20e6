pub mod import;
pub mod master;
pub mod report;
pub mod scenario;
pub mod sweep;
pub mod verify;

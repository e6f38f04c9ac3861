//! Not an entry: the header repair that the checkpoint entries (`checkpoint.rs`,
//! `sim_checkpoint.rs`) share, included by each with `#[path]`.
use rrs_std::checkpoint::HEADER_LEN;

/// `data` with the checkpoint header's payload length (bytes 12..20) and CRC-32 (bytes 20..24)
/// set to those of the payload that follows it, the rest of the header as it is (so that
/// mutations reach the decoder instead of the checksum); `None` when `data` is shorter than a
/// header.
pub fn with_payload_header(data: &[u8]) -> Option<Vec<u8>> {
    let payload = data.get(HEADER_LEN..)?;
    let mut fixed = data.to_vec();
    fixed[12..20].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    fixed[20..24].copy_from_slice(&crc32fast::hash(payload).to_le_bytes());
    Some(fixed)
}

#[cfg(test)]
mod tests {
    use super::{HEADER_LEN, with_payload_header};

    /// A checkpoint whose length and CRC were damaged gets back the header that
    /// `checkpoint::to_bytes` wrote; one shorter than a header gets none.
    #[test]
    fn the_repair_gives_back_the_header_the_writer_wrote() {
        let written = rrs_std::checkpoint::to_bytes(&(7u32, -2.5f64, "payload")).unwrap();
        let mut damaged = written.clone();
        damaged[12..24].fill(0xa5);
        assert_ne!(damaged, written);
        assert_eq!(with_payload_header(&damaged), Some(written.clone()));
        assert_eq!(with_payload_header(&written), Some(written.clone()));
        assert_eq!(with_payload_header(&written[..HEADER_LEN - 1]), None);
        let empty_payload = &written[..HEADER_LEN];
        assert_eq!(with_payload_header(empty_payload).unwrap()[12..20], [0; 8]);
    }
}

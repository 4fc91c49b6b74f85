//! A zip archive of (name, body) entries, stored uncompressed; entries the zip writer refuses
//! are left out. Shared by the `fmu_archive` and `ssp_reader` fuzz targets.
use std::io::Write;

/// The zip of `entries`.
pub fn zip_of(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = zip::ZipWriter::new(&mut out);
        for (name, body) in entries {
            let opts = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Stored);
            if w.start_file(name.as_str(), opts).is_ok() {
                let _ = w.write_all(body);
            }
        }
        let _ = w.finish();
    }
    out.into_inner()
}

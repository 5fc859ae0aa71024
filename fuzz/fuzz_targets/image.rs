//! Images through the one decode path of the CLI and the explorer (`LinearImage::from_bytes`:
//! PNG, JPEG with the truncation check, TIFF, OpenEXR with its spectral-channel count, Radiance
//! HDR, …): any bytes end in an image or an error, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use metamer::core::image::LinearImage;

fuzz_target!(|data: &[u8]| {
    if let Ok(image) = LinearImage::from_bytes("fuzz", data) {
        assert!(image.width > 0 && image.height > 0);
        assert_eq!(image.len(), image.width * image.height);
        // Every pixel can be read, and the note about a spectral input is computed.
        let _ = image.linear(image.len() - 1);
        let _ = image.input_note();
    }
});

//! The one codec: a frame is `MAGIC` (2 bytes) + protocol version (u16, little endian) + the
//! postcard encoding of a [`Message`].
//!
//! The version sits outside the postcard body so that a frame of another protocol version is
//! reported as [`DecodeError::WrongVersion`] instead of as garbage.

use crate::message::Message;

/// The protocol version this build speaks. Bump it on any change of a type in
/// [`crate::message`] (see `docs/PROTOCOL.md`, "Versioning").
pub const PROTOCOL_VERSION: u16 = 2;

/// The two bytes every frame starts with: ASCII `"FL"`.
pub const MAGIC: [u8; 2] = *b"FL";

/// Length of the frame prefix (magic + version) before the postcard body.
pub const PREFIX_BYTES: usize = 4;

/// The largest frame accepted by [`decode`], checked before anything is parsed: 64 KiB.
///
/// A `State` with about 8 000 components would reach it; real frames are a few hundred bytes.
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024;

/// Why bytes could not be turned into a [`Message`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// The frame exceeds [`MAX_MESSAGE_BYTES`]; it was not parsed.
    #[error(
        "frame of {len} bytes exceeds the limit of {max} bytes; the sender must send smaller messages"
    )]
    TooLarge {
        /// The frame's length.
        len: usize,
        /// The limit, [`MAX_MESSAGE_BYTES`].
        max: usize,
    },
    /// The frame is shorter than the 4-byte prefix.
    #[error(
        "frame of {len} bytes is shorter than the {PREFIX_BYTES}-byte prefix; it is not a Flotilla message"
    )]
    Truncated {
        /// The frame's length.
        len: usize,
    },
    /// The frame does not start with [`MAGIC`].
    #[error(
        "frame starts with {got:02x?} instead of the magic {MAGIC:02x?}; it is not a Flotilla message"
    )]
    BadMagic {
        /// The first two bytes found.
        got: [u8; 2],
    },
    /// The frame is of another protocol version.
    #[error(
        "frame of protocol version {got}, this build speaks {PROTOCOL_VERSION}; run the same flotilla build everywhere"
    )]
    WrongVersion {
        /// The version found in the frame prefix.
        got: u16,
    },
    /// The body is not a valid postcard encoding of a [`Message`].
    #[error("malformed message body: {0}; the sender's build or the bytes are corrupt")]
    Malformed(#[from] postcard::Error),
    /// A valid message was followed by extra bytes.
    #[error("{count} unexpected bytes after the message; the frame is corrupt")]
    TrailingBytes {
        /// How many bytes were left over.
        count: usize,
    },
}

/// Encodes a message into a frame: [`MAGIC`], [`PROTOCOL_VERSION`] (u16 LE), postcard body.
///
/// The frame prefix always carries [`PROTOCOL_VERSION`], whatever `header.version` says.
/// Frames longer than [`MAX_MESSAGE_BYTES`] are produced but every receiver rejects them.
///
/// ```
/// use wire::{decode, encode, Header, Message, Sender};
/// let message = Message::State { header: Header::new("run", Sender::Agent(1), 7, 0.07), xi: vec![0.5, 1.5] };
/// let frame = encode(&message);
/// assert_eq!(&frame[..2], b"FL");
/// assert_eq!(decode(&frame), Ok(message));
/// ```
pub fn encode(message: &Message) -> Vec<u8> {
    let mut frame = Vec::with_capacity(64);
    frame.extend_from_slice(&MAGIC);
    frame.extend_from_slice(&PROTOCOL_VERSION.to_le_bytes());
    // Invariant: postcard only fails to serialize for sequences of unknown length, buffers that
    // are full (a Vec grows) or custom serializer errors; the derived impls of `Message` produce
    // none of these, so this cannot fail.
    postcard::to_extend(message, frame).expect("postcard serialization of Message is infallible")
}

/// Decodes a frame produced by [`encode`].
///
/// Checks, in order: the size limit, the prefix length, the magic, the version, the body, and
/// that nothing follows the body. Never panics, whatever the input. Does not check the
/// contents (run id, sender, finiteness): that is [`crate::validate()`]'s job.
pub fn decode(frame: &[u8]) -> Result<Message, DecodeError> {
    if frame.len() > MAX_MESSAGE_BYTES {
        return Err(DecodeError::TooLarge {
            len: frame.len(),
            max: MAX_MESSAGE_BYTES,
        });
    }
    let (prefix, body) = match frame.split_first_chunk::<PREFIX_BYTES>() {
        Some(split) => split,
        None => return Err(DecodeError::Truncated { len: frame.len() }),
    };
    let [m0, m1, v0, v1] = *prefix;
    if [m0, m1] != MAGIC {
        return Err(DecodeError::BadMagic { got: [m0, m1] });
    }
    let version = u16::from_le_bytes([v0, v1]);
    if version != PROTOCOL_VERSION {
        return Err(DecodeError::WrongVersion { got: version });
    }
    let (message, rest) = postcard::take_from_bytes::<Message>(body)?;
    if !rest.is_empty() {
        return Err(DecodeError::TrailingBytes { count: rest.len() });
    }
    Ok(message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::message::{Header, Sender};
    use crate::test_support::arb_message;
    use proptest::prelude::*;

    fn state() -> Message {
        Message::State {
            header: Header::new("run-a", Sender::Agent(4), 12, 0.12),
            xi: vec![1.0, -2.5, 3.25],
        }
    }

    proptest! {
        #[test]
        fn every_message_round_trips(message in arb_message()) {
            let frame = encode(&message);
            prop_assert_eq!(decode(&frame), Ok(message));
        }

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
            let _ = decode(&bytes);
        }

        #[test]
        fn random_bodies_behind_a_valid_prefix_never_panic(
            body in proptest::collection::vec(any::<u8>(), 0..512)
        ) {
            let mut frame = MAGIC.to_vec();
            frame.extend_from_slice(&PROTOCOL_VERSION.to_le_bytes());
            frame.extend_from_slice(&body);
            let _ = decode(&frame);
        }

        #[test]
        fn every_strict_prefix_of_a_frame_is_rejected(message in arb_message()) {
            let frame = encode(&message);
            for len in 0..frame.len() {
                prop_assert!(decode(&frame[..len]).is_err(), "prefix of {} bytes accepted", len);
            }
        }

        #[test]
        fn single_byte_corruption_never_panics(message in arb_message(), index in any::<usize>(), byte in any::<u8>()) {
            let mut frame = encode(&message);
            let at = index % frame.len();
            frame[at] = byte;
            let _ = decode(&frame);
        }
    }

    #[test]
    fn truncated_prefix_is_reported() {
        let frame = encode(&state());
        assert_eq!(decode(&frame[..3]), Err(DecodeError::Truncated { len: 3 }));
        assert_eq!(decode(&[]), Err(DecodeError::Truncated { len: 0 }));
    }

    #[test]
    fn truncated_body_is_malformed() {
        let frame = encode(&state());
        assert_eq!(
            decode(&frame[..frame.len() - 1]),
            Err(DecodeError::Malformed(
                postcard::Error::DeserializeUnexpectedEnd
            ))
        );
    }

    #[test]
    fn wrong_magic_is_reported() {
        let mut frame = encode(&state());
        frame[0] = b'X';
        assert_eq!(
            decode(&frame),
            Err(DecodeError::BadMagic { got: [b'X', b'L'] })
        );
    }

    #[test]
    fn wrong_version_is_reported_not_malformed() {
        let mut frame = encode(&state());
        let other = PROTOCOL_VERSION.wrapping_add(1);
        frame[2..4].copy_from_slice(&other.to_le_bytes());
        assert_eq!(
            decode(&frame),
            Err(DecodeError::WrongVersion { got: other })
        );
        // Even a body that is garbage for this version is reported by its version.
        let mut frame = MAGIC.to_vec();
        frame.extend_from_slice(&other.to_le_bytes());
        frame.extend_from_slice(&[0xff; 10]);
        assert_eq!(
            decode(&frame),
            Err(DecodeError::WrongVersion { got: other })
        );
    }

    #[test]
    fn oversize_frames_are_rejected_before_parsing() {
        let mut frame = encode(&state());
        frame.resize(MAX_MESSAGE_BYTES + 1, 0);
        assert_eq!(
            decode(&frame),
            Err(DecodeError::TooLarge {
                len: MAX_MESSAGE_BYTES + 1,
                max: MAX_MESSAGE_BYTES
            })
        );
        // Too large is checked before magic.
        let garbage = vec![0u8; MAX_MESSAGE_BYTES + 10];
        assert!(matches!(
            decode(&garbage),
            Err(DecodeError::TooLarge { .. })
        ));
    }

    #[test]
    fn a_frame_just_under_the_limit_is_parsed() {
        // A State with as many components as fit under MAX_MESSAGE_BYTES is still accepted.
        let header = Header::new("r", Sender::Agent(1), 0, 0.0);
        let components = (MAX_MESSAGE_BYTES - 64) / 8;
        let message = Message::State {
            header,
            xi: vec![0.0; components],
        };
        let frame = encode(&message);
        assert!(frame.len() <= MAX_MESSAGE_BYTES);
        assert!(frame.len() > MAX_MESSAGE_BYTES - 100);
        assert_eq!(decode(&frame), Ok(message));
    }

    #[test]
    fn trailing_garbage_is_reported() {
        let mut frame = encode(&state());
        frame.extend_from_slice(&[1, 2, 3]);
        assert_eq!(decode(&frame), Err(DecodeError::TrailingBytes { count: 3 }));
    }

    #[test]
    fn frame_prefix_is_magic_then_version_le() {
        let frame = encode(&state());
        assert_eq!(&frame[..2], &MAGIC);
        assert_eq!(u16::from_le_bytes([frame[2], frame[3]]), PROTOCOL_VERSION);
    }

    /// Pins the body layout of one message. If this fails, the wire format changed: bump
    /// `PROTOCOL_VERSION` and update this test and `docs/PROTOCOL.md`.
    #[test]
    fn body_layout_of_protocol_version_2_is_stable() {
        let message = Message::State {
            header: Header::new("ab", Sender::Agent(3), 300, 0.5).sent_at(200),
            xi: vec![1.0],
        };
        let mut expected = vec![b'F', b'L', 2, 0];
        expected.push(0); // Message::State discriminant (varint)
        expected.push(2); // header.version = 2 (varint)
        expected.extend_from_slice(&[2, b'a', b'b']); // run_id: length varint + UTF-8
        expected.extend_from_slice(&[0, 3]); // Sender::Agent discriminant, id 3
        expected.extend_from_slice(&[0xac, 0x02]); // stamp 300 (varint)
        expected.extend_from_slice(&0.5f64.to_le_bytes()); // time
        expected.extend_from_slice(&[0xc8, 0x01]); // sent_us 200 (varint)
        expected.push(1); // xi length
        expected.extend_from_slice(&1.0f64.to_le_bytes());
        assert_eq!(PROTOCOL_VERSION, 2);
        assert_eq!(encode(&message), expected);
    }
}

//! Byte-order-aware reads and writes of the FFF fields.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Order {
    Little,
    Big,
}

impl Order {
    pub(crate) fn big(big: bool) -> Order {
        if big {
            Order::Big
        } else {
            Order::Little
        }
    }
}

pub(crate) fn u16_at(b: &[u8], at: usize, o: Order) -> Option<u16> {
    let s = b.get(at..at.checked_add(2)?)?;
    let a = [s[0], s[1]];
    Some(match o {
        Order::Little => u16::from_le_bytes(a),
        Order::Big => u16::from_be_bytes(a),
    })
}

pub(crate) fn u32_at(b: &[u8], at: usize, o: Order) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    let a = [s[0], s[1], s[2], s[3]];
    Some(match o {
        Order::Little => u32::from_le_bytes(a),
        Order::Big => u32::from_be_bytes(a),
    })
}

pub(crate) fn f32_at(b: &[u8], at: usize, o: Order) -> Option<f64> {
    u32_at(b, at, o).map(|v| f64::from(f32::from_bits(v)))
}

pub(crate) fn put_u16(out: &mut [u8], at: usize, v: u16, o: Order) {
    let b = match o {
        Order::Little => v.to_le_bytes(),
        Order::Big => v.to_be_bytes(),
    };
    out[at..at + 2].copy_from_slice(&b);
}

pub(crate) fn put_u32(out: &mut [u8], at: usize, v: u32, o: Order) {
    let b = match o {
        Order::Little => v.to_le_bytes(),
        Order::Big => v.to_be_bytes(),
    };
    out[at..at + 4].copy_from_slice(&b);
}

pub(crate) fn put_f32(out: &mut [u8], at: usize, v: f64, o: Order) {
    put_u32(out, at, (v as f32).to_bits(), o);
}

/// A NUL-terminated string field, with non-printable bytes shown as `?`.
pub(crate) fn string_at(b: &[u8], at: usize, len: usize) -> Option<String> {
    let s = b.get(at..at.checked_add(len)?)?;
    let text: String = s
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| {
            if c.is_ascii_graphic() || c == b' ' {
                c as char
            } else {
                '?'
            }
        })
        .collect();
    let text = text.trim().to_string();
    Some(text)
}

pub(crate) fn non_empty(s: Option<String>) -> Option<String> {
    s.filter(|s| !s.is_empty())
}

/// The byte order of a record from its leading marker (2 in the record's own order).
pub(crate) fn record_order(data: &[u8]) -> Option<Order> {
    match data.get(0..2)? {
        [2, 0] => Some(Order::Little),
        [0, 2] => Some(Order::Big),
        _ => None,
    }
}

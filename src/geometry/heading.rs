//! The drone's headings: the 36 multiples of 10°, counter-clockwise from
//! East. A direction only; how far a move goes is the world's rule
//! (`world::Rules::step`).

/// A compass heading that is a multiple of 10° in `0..=350`.
///
/// # Units
///
/// Degrees counter-clockwise from East: 0 is East (+longitude), 90 North
/// (+latitude), 180 West, 270 South. This is *not* a navigation bearing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Heading(u16);

impl Heading {
    /// All 36 headings, 0, 10, ..., 350.
    pub const ALL: [Heading; 36] = {
        let mut all = [Heading(0); 36];
        let mut i = 0;
        while i < 36 {
            all[i] = Heading(i as u16 * 10);
            i += 1;
        }
        all
    };

    /// The heading for `degrees`, if it is a multiple of 10 in `0..=350`.
    pub fn new(degrees: u16) -> Option<Heading> {
        (degrees.is_multiple_of(10) && degrees <= 350).then_some(Heading(degrees))
    }

    /// The heading in degrees.
    pub fn degrees(self) -> u16 {
        self.0
    }

    /// Index 0..36 in [`Heading::ALL`].
    pub fn index(self) -> usize {
        usize::from(self.0 / 10)
    }

    /// The heading back: 180° round (a move and then one of this heading
    /// end where the first began, up to rounding).
    pub fn opposite(self) -> Heading {
        Heading((self.0 + 180) % 360)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headings_are_multiples_of_ten() {
        assert!(Heading::new(350).is_some());
        assert!(Heading::new(360).is_none());
        assert!(Heading::new(15).is_none());
        assert_eq!(Heading::ALL[35].degrees(), 350);
    }

    #[test]
    fn the_opposite_heading_points_back() {
        assert_eq!(Heading::ALL[0].opposite().degrees(), 180);
        assert_eq!(Heading::ALL[20].opposite().degrees(), 20);
        assert!(Heading::ALL.iter().all(|h| h.opposite().opposite() == *h && h.opposite() != *h));
    }
}

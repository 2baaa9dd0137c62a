//! Fixed-length number arrays in TOML inputs, read strictly: `[x, y]` where two numbers are
//! meant. serde's arrays `[f64; N]` take the first N elements of a longer sequence and drop
//! the rest silently, so `waypoints_m = [[0, 3, 5]]` would read as `[0, 3]`; these readers
//! refuse any other length with serde's `invalid length` error, which the TOML reader places
//! at the array's line and column. Use with `#[serde(deserialize_with = "…")]`.

use serde::de::{Deserialize, Deserializer, Error};

struct Expected(usize);

impl serde::de::Expected for Expected {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "exactly {} numbers", self.0)
    }
}

fn exact<E: Error, const N: usize>(v: Vec<f64>) -> Result<[f64; N], E> {
    let n = v.len();
    v.try_into().map_err(|_| E::invalid_length(n, &Expected(N)))
}

/// `[f64; N]`, exactly N numbers.
pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    exact(Vec::<f64>::deserialize(d)?)
}

/// `Option<[f64; N]>` (with `#[serde(default)]` for an absent key), exactly N numbers.
pub fn option_array<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    Option::<Vec<f64>>::deserialize(d)?.map(exact).transpose()
}

/// Element `i` of a list of arrays, exactly N numbers (the error names the element).
fn element<E: Error, const N: usize>((i, v): (usize, Vec<f64>)) -> Result<[f64; N], E> {
    exact(v).map_err(|e: E| E::custom(format_args!("element [{i}]: {e}")))
}

/// `Vec<[f64; N]>`, each element exactly N numbers.
pub fn vec_of_arrays<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Vec<[f64; N]>, D::Error> {
    Vec::<Vec<f64>>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(element)
        .collect()
}

/// `Option<Vec<[f64; N]>>` (with `#[serde(default)]`), each element exactly N numbers.
pub fn option_vec_of_arrays<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<Vec<[f64; N]>>, D::Error> {
    Option::<Vec<Vec<f64>>>::deserialize(d)?
        .map(|v| v.into_iter().enumerate().map(element).collect())
        .transpose()
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    struct T {
        #[serde(deserialize_with = "super::array")]
        a: [f64; 2],
        #[serde(default, deserialize_with = "super::option_array")]
        b: Option<[f64; 3]>,
        #[serde(default, deserialize_with = "super::option_vec_of_arrays")]
        c: Option<Vec<[f64; 2]>>,
    }

    #[test]
    fn exactly_n_numbers_or_an_error() {
        let ok: T = serde_json::from_str(r#"{"a": [1, 2], "c": [[0, 1], [2, 3]]}"#).unwrap();
        assert_eq!((ok.a, ok.b, ok.c.unwrap().len()), ([1.0, 2.0], None, 2));
        for bad in [
            r#"{"a": [1, 2, 3]}"#,
            r#"{"a": [1]}"#,
            r#"{"a": [1, 2], "b": [1, 2, 3, 4]}"#,
            r#"{"a": [1, 2], "c": [[0, 1], [2, 3, 4]]}"#,
        ] {
            let e = serde_json::from_str::<T>(bad).unwrap_err().to_string();
            assert!(
                e.contains("invalid length") && e.contains("exactly"),
                "{bad}: {e}"
            );
        }
        // A list names the element.
        let e = serde_json::from_str::<T>(r#"{"a": [1, 2], "c": [[0, 1], [2, 3, 4]]}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("element [1]"), "{e}");
    }
}

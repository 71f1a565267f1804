//! How a parameter is declared: once, in the [`parameter_group!`] of its struct, with its
//! meaning (the doc comment), its default, its [`Field`] (path, name with unit, static
//! range), the condition under which it is used, and its FMU variable (value reference, name,
//! unit, display unit, description). From that one entry come the struct field, its
//! `Default`, the `Field` constant every check reports under, the range check of
//! `ModelParameters::check` (or `Loads::check`) and the row of the FMU's variable table
//! (`modelDescription`). Rules that depend on other fields stay as code in
//! `pipeline::check` and the stages, reporting under the same `Field`.

use crate::error::{Field, Range, Result};

/// A declared Enumeration type: the items an enum field takes through the FMU.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumerationType {
    /// Type name.
    pub name: &'static str,
    /// Its items: (name, value, description).
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// An enum parameter with its FMU items (declared by [`enumeration!`]).
pub trait Enumeration: Copy + Sized + 'static {
    /// The declared type.
    const TYPE: &'static EnumerationType;
    /// The item value of `self`.
    fn item(self) -> i32;
    /// The variant of item value `item`, if any.
    fn from_item(item: i32) -> Option<Self>;
}

/// How the FMU variable of a parameter reads and writes its field in `R` (the
/// [`ModelParameters`](super::ModelParameters) or the [`Loads`](super::Loads)).
pub enum Access<R: 'static> {
    /// An `f64` field, or an `Option<f64>` one (0 for `None`).
    Real {
        /// The value.
        get: fn(&R) -> f64,
        /// Sets it.
        set: fn(&mut R, f64),
    },
    /// An unsigned integer field (saturated to `i32::MAX` when read).
    Integer {
        /// The value.
        get: fn(&R) -> i32,
        /// Sets it.
        set: fn(&mut R, i32),
    },
    /// A `bool` field.
    Boolean {
        /// The value.
        get: fn(&R) -> bool,
        /// Sets it.
        set: fn(&mut R, bool),
    },
    /// A `String` field.
    String {
        /// The value.
        get: fn(&R) -> &str,
        /// Sets it.
        set: fn(&mut R, &str),
    },
    /// An enum field; `set` returns false for a value of no item.
    Enumeration {
        /// The declared type.
        ty: &'static EnumerationType,
        /// Item value of the field.
        get: fn(&R) -> i32,
        /// Sets the field from an item value.
        set: fn(&mut R, i32) -> bool,
    },
}

impl<R> Clone for Access<R> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<R> Copy for Access<R> {}

impl<R> std::fmt::Debug for Access<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Access::Real { .. } => "Real",
            Access::Integer { .. } => "Integer",
            Access::Boolean { .. } => "Boolean",
            Access::String { .. } => "String",
            Access::Enumeration { .. } => "Enumeration",
        })
    }
}

/// The FMU variable of a parameter or load.
#[derive(Debug)]
pub struct Variable<R: 'static> {
    /// Value reference, unique over all variables; stable once released.
    pub value_reference: u32,
    /// FMI name (structured naming convention).
    pub name: &'static str,
    /// Unit (SI), as `modelDescription::UNITS` names it.
    pub unit: Option<&'static str>,
    /// Display unit, declared under the unit.
    pub display_unit: Option<&'static str>,
    /// One-line description (with the meaning of the value 0 for optional fields).
    pub description: &'static str,
    /// Whether 0 stands for `None` (an optional Real: "from the designation" / "derived").
    pub optional: bool,
    /// Declared FMI minimum: the range's, 0 ("none") for an optional field, the type's for
    /// an integer.
    pub min: Option<f64>,
    /// Declared FMI maximum: the range's, or the type's for an integer.
    pub max: Option<f64>,
    /// Getter and setter of the field.
    pub access: Access<R>,
}

/// One declared parameter or load.
#[derive(Debug)]
pub struct Parameter<R: 'static> {
    /// Its path, name and static range.
    pub field: Field,
    /// Whether the value is used (and so checked) in these parameters: false for a value an
    /// explicit alternative overrides (k_m with Eq. 24 off, Johnson-Cook's state under a given
    /// sigma_y, the explicit solver's settings with the static one).
    pub applies: fn(&R) -> bool,
    /// Checks the value against `field.range` (an optional field only when it is `Some`).
    pub check: fn(&R) -> Result<()>,
    /// Its FMU variable, if the FMU sets it.
    pub variable: Option<Variable<R>>,
}

/// A field type as the declared range checks it.
pub trait Checked {
    /// Checks `self` against `field`'s range.
    fn check(&self, field: &Field) -> Result<()>;
}

impl Checked for f64 {
    fn check(&self, field: &Field) -> Result<()> {
        field.check(*self).map(|_| ())
    }
}

impl Checked for Option<f64> {
    fn check(&self, field: &Field) -> Result<()> {
        self.map_or(Ok(()), |x| field.check(x).map(|_| ()))
    }
}

impl Checked for u64 {
    fn check(&self, field: &Field) -> Result<()> {
        // Exact for the declared integer bounds (below 2^53).
        if field.range.contains(*self as f64) {
            Ok(())
        } else {
            Err(field.error(self, field.range.text()))
        }
    }
}

impl Checked for u32 {
    fn check(&self, field: &Field) -> Result<()> {
        u64::from(*self).check(field)
    }
}

impl Checked for bool {
    fn check(&self, _: &Field) -> Result<()> {
        Ok(())
    }
}

impl Checked for String {
    fn check(&self, _: &Field) -> Result<()> {
        Ok(())
    }
}

/// A field type the FMU reaches as an fmi2Real.
pub trait RealValue {
    /// Whether 0 stands for `None` ("from the designation" / "derived").
    const OPTIONAL: bool;
    /// The FMU's value.
    fn to_real(&self) -> f64;
    /// From the FMU's value.
    fn from_real(x: f64) -> Self;
}

impl RealValue for f64 {
    const OPTIONAL: bool = false;
    fn to_real(&self) -> f64 {
        *self
    }
    fn from_real(x: f64) -> Self {
        x
    }
}

impl RealValue for Option<f64> {
    const OPTIONAL: bool = true;
    fn to_real(&self) -> f64 {
        self.unwrap_or(0.0)
    }
    fn from_real(x: f64) -> Self {
        if x == 0.0 {
            None
        } else {
            Some(x)
        }
    }
}

/// A field type the FMU reaches as an fmi2Integer.
pub trait IntegerValue {
    /// The FMU's value, saturated to `i32::MAX`; the declared max of these variables is at
    /// most `i32::MAX`, so a value set through the FMU never saturates.
    fn to_integer(&self) -> i32;
    /// From the FMU's value.
    fn from_integer(x: i32) -> Self;
}

impl IntegerValue for u64 {
    fn to_integer(&self) -> i32 {
        i32::try_from(*self).unwrap_or(i32::MAX)
    }
    fn from_integer(x: i32) -> Self {
        x as u64
    }
}

impl IntegerValue for u32 {
    fn to_integer(&self) -> i32 {
        i32::try_from(*self).unwrap_or(i32::MAX)
    }
    fn from_integer(x: i32) -> Self {
        x as u32
    }
}

/// The FMI min and max of a Real variable: the range's ends, 0 ("none") as the min of an
/// optional field.
pub const fn real_limits(range: Range, optional: bool) -> (Option<f64>, Option<f64>) {
    (if optional { Some(0.0) } else { range.min.value() }, range.max.value())
}

/// The FMI min and max of an unsigned Integer variable: the range's ends, else 0 and
/// `i32::MAX`.
pub const fn integer_limits(range: Range) -> (Option<f64>, Option<f64>) {
    let min = match range.min.value() {
        Some(m) => m,
        None => 0.0,
    };
    let max = match range.max.value() {
        Some(m) => m,
        None => i32::MAX as f64,
    };
    (Some(min), Some(max))
}

/// Something that lists its declared parameters (a group struct).
pub trait Declared<R: 'static> {
    /// Appends the declarations of its fields, in field order, nested groups in place.
    fn declare(out: &mut Vec<&'static Parameter<R>>);
}

/// Declares an enum parameter type with its FMU items:
/// `pub enum Kind as "FmiTypeName" { /// doc \n Variant = (1, "itemName", "description"), }`.
macro_rules! enumeration {
    (
        $(#[$attr:meta])*
        pub enum $name:ident as $fmi:literal {
            $(
                $(#[$vattr:meta])*
                $variant:ident = ($value:literal, $item:literal, $description:literal),
            )*
        }
    ) => {
        $(#[$attr])*
        pub enum $name {
            $(
                $(#[$vattr])*
                $variant,
            )*
        }

        impl $crate::parameters::declaration::Enumeration for $name {
            const TYPE: &'static $crate::parameters::declaration::EnumerationType =
                &$crate::parameters::declaration::EnumerationType {
                    name: $fmi,
                    items: &[$(($item, $value, $description)),*],
                };
            fn item(self) -> i32 {
                match self {
                    $(Self::$variant => $value,)*
                }
            }
            fn from_item(item: i32) -> Option<Self> {
                match item {
                    $($value => Some(Self::$variant),)*
                    _ => None,
                }
            }
        }

        impl $crate::parameters::declaration::Checked for $name {
            fn check(&self, _: &$crate::error::Field) -> $crate::error::Result<()> {
                Ok(())
            }
        }
    };
}

/// The path of a field as text: `(ModelParameters.process) cutting_speed` ->
/// `"ModelParameters.process.cutting_speed"`.
macro_rules! field_path {
    (($root:ident $(. $segment:ident)*) $field:ident) => {
        concat!(stringify!($root), $(".", stringify!($segment),)* ".", stringify!($field))
    };
}

/// The root type of a path: `(ModelParameters.process)` -> `ModelParameters`.
macro_rules! path_root {
    (($root:ident $(. $segment:ident)*)) => {
        $crate::parameters::$root
    };
}

/// The field of `$p` at the path: `(ModelParameters.process) p cutting_speed` ->
/// `p.process.cutting_speed`.
macro_rules! field_of {
    (($root:ident $(. $segment:ident)*) $p:ident $field:ident) => {
        $p $(. $segment)* . $field
    };
}

/// The [`Access`] of a field by its FMI type.
macro_rules! field_access {
    (Real $path:tt $ty:ty, $field:ident) => {
        $crate::parameters::declaration::Access::Real {
            get: |p| $crate::parameters::declaration::RealValue::to_real(&field_of!($path p $field)),
            set: |p, x| field_of!($path p $field) = <$ty as $crate::parameters::declaration::RealValue>::from_real(x),
        }
    };
    (Integer $path:tt $ty:ty, $field:ident) => {
        $crate::parameters::declaration::Access::Integer {
            get: |p| $crate::parameters::declaration::IntegerValue::to_integer(&field_of!($path p $field)),
            set: |p, x| {
                field_of!($path p $field) = <$ty as $crate::parameters::declaration::IntegerValue>::from_integer(x)
            },
        }
    };
    (Boolean $path:tt $ty:ty, $field:ident) => {
        $crate::parameters::declaration::Access::Boolean {
            get: |p| field_of!($path p $field),
            set: |p, x| field_of!($path p $field) = x,
        }
    };
    (String $path:tt $ty:ty, $field:ident) => {
        $crate::parameters::declaration::Access::String {
            get: |p| &field_of!($path p $field),
            set: |p, s| field_of!($path p $field) = s.to_string(),
        }
    };
    (Enumeration $path:tt $ty:ty, $field:ident) => {
        $crate::parameters::declaration::Access::Enumeration {
            ty: <$ty as $crate::parameters::declaration::Enumeration>::TYPE,
            get: |p| $crate::parameters::declaration::Enumeration::item(field_of!($path p $field)),
            set: |p, x| match <$ty as $crate::parameters::declaration::Enumeration>::from_item(x) {
                Some(v) => {
                    field_of!($path p $field) = v;
                    true
                }
                None => false,
            },
        }
    };
}

/// The FMI min and max of a variable by its FMI type.
macro_rules! field_limits {
    (Real $ty:ty, $range:expr) => {
        $crate::parameters::declaration::real_limits(
            $range,
            <$ty as $crate::parameters::declaration::RealValue>::OPTIONAL,
        )
    };
    (Integer $ty:ty, $range:expr) => {
        $crate::parameters::declaration::integer_limits($range)
    };
    ($kind:ident $ty:ty, $range:expr) => {
        (None, None)
    };
}

/// Whether 0 stands for `None` in a variable by its FMI type.
macro_rules! field_optional {
    (Real $ty:ty) => {
        <$ty as $crate::parameters::declaration::RealValue>::OPTIONAL
    };
    ($kind:ident $ty:ty) => {
        false
    };
}

/// A declared range, [`Range::FINITE`] when none is given.
macro_rules! declared_range {
    () => {
        $crate::error::Range::FINITE
    };
    ($min:expr, $max:expr) => {
        $crate::error::Range { min: $min, max: $max }
    };
}

/// When a declared value is used, always when no condition is given.
macro_rules! declared_condition {
    () => {
        |_| true
    };
    ($when:expr) => {
        $when
    };
}

/// An optional display unit.
macro_rules! optional_text {
    () => {
        None
    };
    ($text:literal) => {
        Some($text)
    };
}

/// Declares one group of parameters: the struct with its doc comments, its `Default` (the
/// default after each field's `=`), and for each field after `=>` its [`Field`] constant (in
/// the group's module `fields`), its static range, the condition under which it is used and
/// its FMU variable:
///
/// ```text
/// parameter_group! {
///     /// Process kinematics and the machine.
///     #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
///     pub struct ProcessParameters in (ModelParameters.process) {
///         /// Cutting speed v_s [m/s]. Default 24 (paper Table 1).
///         pub cutting_speed: f64 = 24.0
///             => CUTTING_SPEED "cutting_speed_m_per_s", range Exclusive(0.0), Inclusive(500.0),
///             fmi Real 1040 "v_s" unit "m/s": "cutting speed v_s";
///     }
/// }
/// ```
///
/// A field of a nested group is written `pub name: Type = default, nested;`: its own
/// declarations come in its place.
macro_rules! parameter_group {
    (
        $(#[$attr:meta])*
        pub struct $group:ident in $path:tt {
            $(
                $(#[$field_attr:meta])*
                pub $field:ident: $ty:ty = $default:expr
                $(, $nested:ident)?
                $(=> $id:ident $name:literal
                    $(, range $min:expr, $max:expr)?
                    $(, when $when:expr)?
                    $(, fmi $kind:ident $vr:literal $fmi_name:literal
                        $(unit $unit:literal $(in $display:literal)?)? : $description:literal)?
                )?;
            )*
        }
    ) => {
        $(#[$attr])*
        pub struct $group {
            $(
                $(#[$field_attr])*
                pub $field: $ty,
            )*
        }

        impl Default for $group {
            fn default() -> Self {
                Self { $($field: $default,)* }
            }
        }

        /// The [`Field`](crate::error::Field) of every declared parameter of this group.
        pub mod fields {
            #[allow(unused_imports)]
            use super::*;
            $($(
                #[doc = concat!("`", field_path!($path $field), "`")]
                pub const $id: $crate::error::Field = $crate::error::Field {
                    path: field_path!($path $field),
                    name: $name,
                    range: declared_range!($($min, $max)?),
                };
            )?)*
        }

        impl $crate::parameters::declaration::Declared<path_root!($path)> for $group {
            fn declare(out: &mut Vec<&'static $crate::parameters::declaration::Parameter<path_root!($path)>>) {
                $(
                    $(
                        let _ = stringify!($nested);
                        <$ty as $crate::parameters::declaration::Declared<path_root!($path)>>::declare(out);
                    )?
                    $(
                        static $id: $crate::parameters::declaration::Parameter<path_root!($path)> =
                            $crate::parameters::declaration::Parameter {
                                field: fields::$id,
                                applies: declared_condition!($($when)?),
                                check: |p| $crate::parameters::declaration::Checked::check(
                                    &field_of!($path p $field),
                                    &fields::$id,
                                ),
                                variable: declared_variable!($path $ty, $field, fields::$id.range
                                    $(, $kind $vr $fmi_name ($($unit $(, $display)?)?) $description)?),
                            };
                        out.push(&$id);
                    )?
                )*
            }
        }
    };
}

/// The FMU variable of a declaration, `None` without `fmi`.
macro_rules! declared_variable {
    ($path:tt $ty:ty, $field:ident, $range:expr) => {
        None
    };
    ($path:tt $ty:ty, $field:ident, $range:expr, $kind:ident $vr:literal $fmi_name:literal
        ($($unit:literal $(, $display:literal)?)?) $description:literal) => {{
        let (min, max) = field_limits!($kind $ty, $range);
        Some($crate::parameters::declaration::Variable {
            value_reference: $vr,
            name: $fmi_name,
            unit: optional_text!($($unit)?),
            display_unit: optional_text!($($($display)?)?),
            description: $description,
            optional: field_optional!($kind $ty),
            min,
            max,
            access: field_access!($kind $path $ty, $field),
        })
    }};
}
